//! Per-turbine log. (in progress)
