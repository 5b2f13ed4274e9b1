//! Reading and writing DSSAT .CUL cultivar and .ECO ecotype files.
