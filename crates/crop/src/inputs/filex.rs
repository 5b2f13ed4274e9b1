//! Reading a DSSAT FileX (.MZX) experiment into Management values per treatment.
