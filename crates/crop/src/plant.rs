//! The maize plant component: ties phenology, canopy, growth, grain, roots and plant N.
