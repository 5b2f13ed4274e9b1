//! Kernel number around silking (G2, plant growth rate) and grain fill (G3).
