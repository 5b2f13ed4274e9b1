//! Priestley-Taylor potential ET, two-stage soil evaporation, transpiration.
