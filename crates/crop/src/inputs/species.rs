//! CERES-Maize species parameters (MZCER048.SPE): typed, with embedded defaults.
