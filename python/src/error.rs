//! The library's errors as Python exceptions: one base class, a typed subclass for each kind of
//! failure a caller can act on, and the library's own message (with its causes) as the text.

use locomech::analysis::drive::DriveError;
use locomech::analysis::harmonic::HarmonicError;
use locomech::analysis::stability::StabilityError;
use locomech::connection::grid::GridError;
use locomech::connection::{ConnectionError, SliceError};
use locomech::gait::optimize::OptimizeError;
use locomech::gait::{GaitError, InvalidGait};
use locomech::model::ModelError;
use locomech::ode::OdeError;
use locomech::param::InvalidParameter;
use locomech::system::beanie::SimulationError;
use locomech::system::wheeled_chain::ChainError;
use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::PyException;

create_exception!(
    locomech,
    LocomechError,
    PyException,
    "Base class of every error raised by locomech (the message is the library's)."
);
create_exception!(
    locomech,
    SingularShapeError,
    LocomechError,
    "The constraints do not determine the motion at this shape (a singular shape)."
);
create_exception!(
    locomech,
    InvalidParameterError,
    LocomechError,
    "A parameter or input is out of range, not finite, or of the wrong size."
);
create_exception!(
    locomech,
    SlantCrossingError,
    LocomechError,
    "The gait crosses the singular set at a slant, where the connection has a pole."
);
create_exception!(
    locomech,
    RobotFileError,
    LocomechError,
    "A robot file cannot be read or does not describe a usable robot of the asked kind."
);

/// The kind of a failure: which exception class it becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// [`SingularShapeError`].
    Singular,
    /// [`InvalidParameterError`].
    Invalid,
    /// [`SlantCrossingError`].
    Slant,
    /// [`RobotFileError`].
    File,
    /// [`LocomechError`].
    Other,
}

/// A failure of a binding call, classified, with its message (the library's, causes included).
#[derive(Debug, Clone, PartialEq)]
pub struct Error {
    /// Which exception it becomes.
    pub kind: Kind,
    /// The text of the exception.
    pub message: String,
}

/// The result of a binding call before it reaches Python.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An error of `kind` with `message`.
    pub fn new(kind: Kind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
        }
    }

    /// An [`InvalidParameterError`].
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::new(Kind::Invalid, message)
    }

    /// A [`RobotFileError`].
    pub fn file(message: impl Into<String>) -> Self {
        Self::new(Kind::File, message)
    }

    /// An error of `kind` whose message is `e`'s with its causes, `: `-separated (the form the
    /// command line prints).
    fn of(kind: Kind, e: &(dyn std::error::Error + 'static)) -> Self {
        let mut message = e.to_string();
        let mut source = e.source();
        while let Some(s) = source {
            let text = s.to_string();
            if !message.contains(&text) {
                message.push_str(": ");
                message.push_str(&text);
            }
            source = s.source();
        }
        Self { kind, message }
    }

    /// The same error with `context` before its message.
    pub fn context(mut self, context: impl std::fmt::Display) -> Self {
        self.message = format!("{context}: {}", self.message);
        self
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        match e.kind {
            Kind::Singular => SingularShapeError::new_err(e.message),
            Kind::Invalid => InvalidParameterError::new_err(e.message),
            Kind::Slant => SlantCrossingError::new_err(e.message),
            Kind::File => RobotFileError::new_err(e.message),
            Kind::Other => LocomechError::new_err(e.message),
        }
    }
}

/// The kind of a connection failure.
fn connection_kind(e: &ConnectionError) -> Kind {
    match e {
        ConnectionError::SingularShape { .. } => Kind::Singular,
        ConnectionError::NonFiniteShape { .. } => Kind::Invalid,
        ConnectionError::NonFiniteInput { .. } => Kind::Invalid,
        ConnectionError::NotRepresentable { .. } => Kind::Other,
    }
}

/// The kind of an integration failure whose right-hand side fails with a connection error.
fn ode_kind(e: &OdeError<ConnectionError>) -> Kind {
    match e {
        OdeError::System { source, .. } => connection_kind(source),
        _ => Kind::Other,
    }
}

/// The kind of a gait failure.
fn gait_kind(e: &GaitError) -> Kind {
    match e {
        GaitError::SlantCrossing { .. } => Kind::Slant,
        GaitError::Connection(c) => connection_kind(c),
        GaitError::Integration(o) => ode_kind(o),
        _ => Kind::Other,
    }
}

impl From<ConnectionError> for Error {
    fn from(e: ConnectionError) -> Self {
        Self::of(connection_kind(&e), &e)
    }
}

impl From<GaitError> for Error {
    fn from(e: GaitError) -> Self {
        Self::of(gait_kind(&e), &e)
    }
}

impl From<OptimizeError> for Error {
    fn from(e: OptimizeError) -> Self {
        let kind = match &e {
            OptimizeError::InvalidParameter { .. }
            | OptimizeError::NoFeasibleStart { .. }
            | OptimizeError::Unreachable { .. }
            | OptimizeError::Gait(_) => Kind::Invalid,
            OptimizeError::Metric(c) => connection_kind(c),
            OptimizeError::Reconstruction(g) => gait_kind(g),
            OptimizeError::ConstraintViolated { .. } | OptimizeError::Solver(_) => Kind::Other,
        };
        Self::of(kind, &e)
    }
}

impl From<HarmonicError> for Error {
    fn from(e: HarmonicError) -> Self {
        let kind = match &e {
            HarmonicError::Gait(g) => gait_kind(g),
            HarmonicError::Degenerate { .. } => Kind::Invalid,
        };
        Self::of(kind, &e)
    }
}

impl From<DriveError> for Error {
    fn from(e: DriveError) -> Self {
        let kind = match &e {
            DriveError::Invalid { .. } => Kind::Invalid,
            DriveError::Connection(c) => connection_kind(c),
            DriveError::Integration(o) => ode_kind(o),
        };
        Self::of(kind, &e)
    }
}

impl From<SimulationError> for Error {
    fn from(e: SimulationError) -> Self {
        let kind = match &e {
            SimulationError::Integration(_) | SimulationError::NotRepresentable { .. } => Kind::Other,
            _ => Kind::Invalid,
        };
        Self::of(kind, &e)
    }
}

impl From<StabilityError> for Error {
    fn from(e: StabilityError) -> Self {
        let kind = match &e {
            StabilityError::Parameter(_) => Kind::Invalid,
            _ => Kind::Other,
        };
        Self::of(kind, &e)
    }
}

/// Errors that are always a bad parameter or input.
macro_rules! invalid {
    ($($t:ty),*) => {
        $(impl From<$t> for Error {
            fn from(e: $t) -> Self {
                Self::of(Kind::Invalid, &e)
            }
        })*
    };
}
invalid!(InvalidParameter, InvalidGait, ChainError, GridError, SliceError);

impl From<ModelError> for Error {
    fn from(e: ModelError) -> Self {
        Self::of(Kind::File, &e)
    }
}
