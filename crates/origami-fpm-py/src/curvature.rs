//! `mesh_curvature`: curvatures of any triangle mesh given as NumPy arrays.

use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Curvatures of a triangle mesh: points (V × 3, m) and faces (F × 3); returns Gaussian (1/m²)
/// and mean (1/m) curvature per vertex (NaN on the boundary), k1, k2 (1/m), the radius (m)
/// and the class.
#[pyfunction]
pub fn mesh_curvature<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    faces: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = points.as_array();
    let f = faces.as_array();
    if p.ncols() != 3 || f.ncols() != 3 {
        return Err(PyValueError::new_err("points and faces must have 3 columns"));
    }
    let nv = p.nrows();
    let x: Vec<nalgebra::Vector3<f64>> = p
        .rows()
        .into_iter()
        .map(|r| nalgebra::Vector3::new(r[0], r[1], r[2]))
        .collect();
    let mut tri = Vec::with_capacity(f.nrows());
    for r in f.rows() {
        if r.iter().any(|&i| i < 0 || i as usize >= nv) {
            return Err(PyValueError::new_err(format!(
                "face {:?} names a vertex outside 0..{nv}",
                r.to_vec()
            )));
        }
        tri.push([r[0] as u32, r[1] as u32, r[2] as u32]);
    }
    let c = origami_fpm::analysis::curvature::curvature(&x, &tri);
    let d = PyDict::new(py);
    d.set_item("gaussian", c.gaussian.into_pyarray(py))?;
    d.set_item("mean", c.mean.into_pyarray(py))?;
    d.set_item("k1", c.k1)?;
    d.set_item("k2", c.k2)?;
    d.set_item("radius", c.radius)?;
    d.set_item("class", c.class)?;
    Ok(d)
}
