//! Nitrate movement with water flow; leaching out of the profile bottom.
