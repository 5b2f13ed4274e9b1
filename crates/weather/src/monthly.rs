//! monthly
