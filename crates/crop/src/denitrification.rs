//! Denitrification of nitrate.
