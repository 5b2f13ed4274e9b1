//! Plant N uptake from soil nitrate and ammonium per layer.
