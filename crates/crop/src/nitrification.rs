//! Nitrification of ammonium to nitrate.
