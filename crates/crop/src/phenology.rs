//! CERES-Maize phenology: thermal time, ISTAGE stages, photoperiod, leaf tips (VSTAGE).
