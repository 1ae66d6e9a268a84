//! OpenSim for strand-sim models: the export of a model to an OpenSim 4 `.osim` file
//! ([`export()`]), the model in OpenSim's joint coordinates ([`Tree`]), and the inspection of
//! its muscles at a pose ([`inspect()`]: path length, moment arms, isometric force), by which
//! our engine and OpenSim can be held against each other on the same model.
//!
//! ```
//! let model = strand_sim::Model::from_json_str(r#"{ "name": "box", "bodies": [
//!     { "name": "box", "mass": 1, "inertia": 0.1, "size": [0.2, 0.1], "position": [0, 1] } ] }"#)
//!     .unwrap();
//! let export = jump_osim::export(&model).unwrap();
//! assert!(export.xml.contains("<PlanarJoint name=\"ground_box\">"));
//! ```

#![warn(missing_docs)]

pub mod coords;
mod error;
pub mod export;
pub mod import;
pub mod inspect;
pub mod xml_read;
mod xml_writer;

pub use coords::{Coordinate, CoordinateKind, Tree};
pub use error::Error;
pub use export::{export, Export};
pub use inspect::{inspect, isometric_force, parse_pose, MuscleReport};
