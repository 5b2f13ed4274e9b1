//! Atmospheric CO2 by year (Mauna Loa annual means) and its effect on growth.
