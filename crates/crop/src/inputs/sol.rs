//! Reading and writing DSSAT .SOL soil profile files.
