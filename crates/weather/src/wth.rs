//! wth
