//! Ritchie-type soil water balance: SCS runoff, infiltration, drainage, upward flow.
