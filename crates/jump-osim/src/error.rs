//! [`Error`]: why a model cannot be exported, inspected or imported, each naming the item at
//! fault and what would fix it.

/// An error of jump-osim.
///
/// ```
/// let e = jump_osim::Error::UnknownCoordinate {
///     name: "kne".into(),
///     valid: vec!["ankle".into(), "knee".into()],
/// };
/// assert_eq!(
///     e.to_string(),
///     "unknown coordinate \"kne\"; the model's coordinates: ankle, knee"
/// );
/// ```
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The model uses something OpenSim's planar subset (or our engine) cannot represent.
    #[error("{element} \"{name}\": {why}")]
    Unsupported {
        /// The kind of item: `joint`, `body`, `muscles[2].nodes[1]`, an XML element's tag.
        element: String,
        /// Its name.
        name: String,
        /// Why, and what would make it representable.
        why: String,
    },
    /// A pose names a coordinate the model does not have.
    #[error("unknown coordinate \"{name}\"; the model's coordinates: {}", .valid.join(", "))]
    UnknownCoordinate {
        /// The name given.
        name: String,
        /// The model's coordinate names, in order.
        valid: Vec<String>,
    },
    /// A pose that cannot be read (`NAME=VALUE,...`).
    #[error("pose {text:?}: {why}")]
    Pose {
        /// The text given.
        text: String,
        /// What is wrong and how to write it.
        why: String,
    },
    /// Malformed XML, at its line and column.
    #[error("{origin}: line {line}, column {column}: malformed XML: {message}")]
    Xml {
        /// The file.
        origin: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The parser's message.
        message: String,
    },
    /// A value of an `.osim` file that is missing or not a number.
    #[error("{origin}: line {line}: {element} \"{name}\": {why}")]
    Value {
        /// The file.
        origin: String,
        /// 1-based line of the element.
        line: u32,
        /// The element's tag.
        element: String,
        /// Its name attribute (or the tag if it has none).
        name: String,
        /// What is wrong.
        why: String,
    },
    /// The model built from an imported file does not load.
    #[error(transparent)]
    Model(#[from] strand_sim::ModelError),
}
