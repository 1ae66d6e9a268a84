//! The exceptions of `jump`, and jump-report's errors as them. A message is the CLI's: the
//! error, then each cause on a line of its own (`  caused by: ...`), as `jump` prints it after
//! `error: `.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::PyErr;

create_exception!(
    jump,
    JumpError,
    PyException,
    "Every error of jump (the CLI's messages)."
);
create_exception!(
    jump,
    ModelError,
    JumpError,
    "A model that does not load: its file, the item, the field and the fix."
);
create_exception!(
    jump,
    SimulationError,
    JumpError,
    "A rollout that cannot be made: its settings or parameters, and the fix."
);
create_exception!(
    jump,
    OptimizeError,
    JumpError,
    "An optimisation that cannot run or in which nothing succeeded."
);
create_exception!(
    jump,
    RunFolderError,
    JumpError,
    "A run folder that cannot be read: the file and what is wrong with it."
);

/// `e` as the CLI prints it (without its `error: `): the message, then every cause.
pub fn message(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(&format!("\n  caused by: {c}"));
        cause = c.source();
    }
    text
}

/// Which exception an error of a call becomes, unless it is a model's.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// [`ModelError`].
    Model,
    /// [`SimulationError`].
    Simulation,
    /// [`OptimizeError`].
    Optimize,
    /// [`RunFolderError`].
    RunFolder,
}

/// An error of kind `kind` with the message `text`.
pub fn raise(kind: Kind, text: String) -> PyErr {
    match kind {
        Kind::Model => ModelError::new_err(text),
        Kind::Simulation => SimulationError::new_err(text),
        Kind::Optimize => OptimizeError::new_err(text),
        Kind::RunFolder => RunFolderError::new_err(text),
    }
}

/// A jump-report error as a Python exception: a model that does not load is [`ModelError`]
/// whatever the call, anything else is of `kind`.
pub fn to_py(e: jump_report::Error, kind: Kind) -> PyErr {
    let kind = match e {
        jump_report::Error::Model(_) => Kind::Model,
        _ => kind,
    };
    raise(kind, message(&e))
}

/// A closure for `map_err` of a jump-report result: [`to_py`] with `kind`.
pub fn of(kind: Kind) -> impl Fn(jump_report::Error) -> PyErr {
    move |e| to_py(e, kind)
}
