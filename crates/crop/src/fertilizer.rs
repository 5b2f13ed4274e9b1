//! Fertilizer placement: materials, depth, partition to NH4/NO3/urea.
