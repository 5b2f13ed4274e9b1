//! Soil organic matter and fresh residue decomposition: mineralization/immobilization.
