//! hydroservo: a hydraulic positional servomechanism with hysteresis backlash and
//! air-in-oil compressibility, after Tran Van Dac's "Digital simulation of hydraulic
//! positional servomechanism considering the hysteresis backlash and the hydraulic fluid
//! compressibility".
//!
//! [`sim`] is the simulation core. It knows nothing of any user interface: it takes
//! parameters in SI units and returns plain data.

pub mod sim;
