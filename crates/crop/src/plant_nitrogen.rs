//! Plant N concentrations, demand and N stress (NSTRES).
