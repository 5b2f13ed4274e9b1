//! Soil temperature per layer (DSSAT/EPIC-style damping from TAV/AMP).
