//! Valve-fault specs, presets and their effect at time t. (in progress)
