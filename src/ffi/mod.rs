//! The C boundary. (in progress)
#![allow(unsafe_code)]
