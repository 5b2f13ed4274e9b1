//! Soil mineral N component: state, daily driver, mass accounting.
