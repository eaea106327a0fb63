//! The Python package `locomech`: the library's robots, gaits, platforms and beanies with numpy
//! arrays in and out. Every number comes from the same library calls as the command line's;
//! this crate converts arguments and results and maps errors to exceptions, nothing more.

mod beanie;
mod convert;
mod error;
mod platform;
mod snake;

use pyo3::prelude::*;

/// The extension module `locomech._locomech` (re-exported by the package `locomech`).
#[pymodule]
fn _locomech(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("LocomechError", py.get_type::<error::LocomechError>())?;
    m.add("SingularShapeError", py.get_type::<error::SingularShapeError>())?;
    m.add("InvalidParameterError", py.get_type::<error::InvalidParameterError>())?;
    m.add("SlantCrossingError", py.get_type::<error::SlantCrossingError>())?;
    m.add("RobotFileError", py.get_type::<error::RobotFileError>())?;
    m.add_class::<snake::Snake>()?;
    m.add_class::<platform::Platform>()?;
    m.add_class::<beanie::Beanie>()?;
    Ok(())
}
