//! Root depth growth and root length density per layer.
