//! The JSON parameter file named by `accINFILE` → validated parameters. (in progress)
