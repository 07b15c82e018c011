//! One turbine. (in progress)
