//! Root water uptake per layer and the water stress factors SWFAC/TURFAC.
