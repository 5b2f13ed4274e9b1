//! CERES-Maize leaf area expansion and senescence (LAI).
