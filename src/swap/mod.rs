//! avrSWAP records. (in progress)
