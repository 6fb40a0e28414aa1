//! Kinematics and dynamics (srex-model): the SREx model, any serial-chain URDF of 1 to
//! `MAX_N` moving joints, subjects, and the algorithms as free functions with the Rust names
//! (the workspace is internal).

use crate::convert::{MAX_N, any_n, mat_out, match_n, vec_finite, vec_out, with_n};
use crate::errors::{model_error, urdf_error, urdf_error_message};
use nalgebra::{Isometry3, Matrix4, SVector};
use numpy::ndarray::Array3;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srex_model::{Model, SrexParams, Subject, UrdfError, Workspace};

/// A human subject (body height `height_m`, m; body mass `mass_kg`, kg) whose arm segments
/// (Winter's table) are strapped to the exoskeleton. `Subject.A` (1.77 m, 75 kg) and
/// `Subject.B` (1.76 m, 80 kg) are the paper's.
#[pyclass(name = "Subject", module = "mstfl", from_py_object, frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySubject(pub Subject);

#[pymethods]
impl PySubject {
    #[new]
    fn new(py: Python<'_>, height_m: f64, mass_kg: f64) -> PyResult<Self> {
        if !(height_m.is_finite() && height_m > 0.0 && mass_kg.is_finite() && mass_kg > 0.0) {
            return Err(model_error(py, format!("Subject: height_m and mass_kg must be finite and > 0, got {height_m} m, {mass_kg} kg")));
        }
        Ok(Self(Subject { height_m, mass_kg }))
    }
    /// Subject A of the paper: 1.77 m, 75 kg.
    #[classattr]
    #[allow(non_snake_case)]
    fn A() -> Self {
        Self(Subject::A)
    }
    /// Subject B of the paper: 1.76 m, 80 kg.
    #[classattr]
    #[allow(non_snake_case)]
    fn B() -> Self {
        Self(Subject::B)
    }
    /// m.
    #[getter]
    fn height_m(&self) -> f64 {
        self.0.height_m
    }
    /// kg.
    #[getter]
    fn mass_kg(&self) -> f64 {
        self.0.mass_kg
    }
    fn __repr__(&self) -> String {
        format!("Subject(height_m={}, mass_kg={})", self.0.height_m, self.0.mass_kg)
    }
}

/// A model of `N` joints.
pub type ModelN<const N: usize> = Model<f64, N>;
any_n!(#[derive(Clone)] #[doc = "A model of any joint count."] pub AnyModel = ModelN);

/// A serial chain of n = 1 to 16 revolute joints (immutable): the 7-joint SREx model from
/// `srex()`, or any chain from `Model.from_urdf_file` / `Model.from_urdf_str` (n is the
/// number of moving joints between the two links). The armature is part of the dynamics
/// everywhere (as Pinocchio's `model.armature`).
#[pyclass(name = "Model", module = "mstfl", from_py_object, frozen)]
#[derive(Clone)]
pub struct PyModel(pub AnyModel);

impl From<Model<f64, 7>> for PyModel {
    fn from(m: Model<f64, 7>) -> Self {
        Self(m.into())
    }
}

fn iso_out(iso: &Isometry3<f64>) -> Matrix4<f64> {
    iso.to_homogeneous()
}

/// Loads a chain with the joint count the URDF has: a first load for one joint reports the
/// count found (`UrdfError::WrongDof`), a second loads that many.
fn load_urdf(py: Python<'_>, load: impl Fn(usize) -> Option<Result<AnyModel, UrdfError>>) -> PyResult<PyModel> {
    let found = match load(1) {
        Some(Ok(m)) => return Ok(PyModel(m)),
        Some(Err(UrdfError::WrongDof { found, .. })) if found > 0 => found,
        Some(Err(e)) => return Err(urdf_error(py, &e)),
        None => unreachable!("1 is a compiled joint count"),
    };
    match load(found) {
        Some(r) => r.map(PyModel).map_err(|e| urdf_error(py, &e)),
        None => Err(urdf_error_message(py, format!("the chain has {found} moving joints; the Python bindings are compiled for 1 to {MAX_N}"))),
    }
}

/// `Some(result)` of `body` loaded for `n` joints, or None if `n` is not compiled.
macro_rules! load_n {
    ($py:expr, $n:expr, $N:ident => $body:expr) => {{
        let r: PyResult<Result<AnyModel, UrdfError>> = with_n!($py, $n, "URDF chain", $N => Ok($body.map(AnyModel::from)));
        r.ok()
    }};
}

fn limits_out<'py, const N: usize>(py: Python<'py>, m: &Model<f64, N>, f: impl Fn(&srex_model::JointLimits<f64>) -> f64) -> Bound<'py, PyArray1<f64>> {
    vec_out(py, &SVector::<f64, N>::from_fn(|i, _| f(&m.limits()[i])))
}

fn with_armature_n<const N: usize>(py: Python<'_>, m: &Model<f64, N>, armature: &Bound<'_, PyAny>) -> PyResult<PyModel>
where
    AnyModel: From<Model<f64, N>>,
{
    let m = m.with_armature(vec_finite::<N>(armature, "armature")?);
    m.validate().map_err(|e| model_error(py, e.to_string()))?;
    Ok(PyModel(m.into()))
}

#[pymethods]
impl PyModel {
    /// Loads the chain `base_link → tip_link` (1 to 16 moving joints) of a URDF file. Raises UrdfError.
    #[staticmethod]
    fn from_urdf_file(py: Python<'_>, path: std::path::PathBuf, base_link: &str, tip_link: &str) -> PyResult<Self> {
        load_urdf(py, |n| load_n!(py, n, N => Model::<f64, N>::from_urdf_file(&path, base_link, tip_link)))
    }
    /// Loads the chain `base_link → tip_link` (1 to 16 moving joints) from URDF text. Raises UrdfError.
    #[staticmethod]
    fn from_urdf_str(py: Python<'_>, xml: &str, base_link: &str, tip_link: &str) -> PyResult<Self> {
        load_urdf(py, |n| load_n!(py, n, N => Model::<f64, N>::from_urdf_str(xml, base_link, tip_link)))
    }
    /// The model as URDF text (links `base_link`, `link1` … `link<n>`, `tool`).
    #[pyo3(signature = (robot_name="srex"))]
    fn to_urdf_string(&self, robot_name: &str) -> String {
        match_n!(AnyModel, &self.0, m => m.to_urdf_string(robot_name))
    }
    /// Joint count n.
    #[getter]
    fn nq(&self) -> usize {
        self.0.n()
    }
    /// Joint names, (n,) strings: the URDF's, or `joint1` … for DH models.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        match_n!(AnyModel, &self.0, m => (0..m.joint_names().len()).map(|i| m.joint_name(i).unwrap_or_default().to_string()).collect())
    }
    /// Link names, (n,) strings: the child link of each moving joint (URDF), or `link1` ….
    #[getter]
    fn link_names(&self) -> Vec<String> {
        match_n!(AnyModel, &self.0, m => (0..m.link_names().len()).map(|i| m.link_name(i).unwrap_or_default().to_string()).collect())
    }
    /// The robot's own configuration: the middle of each joint's limits, 0 where a limit is
    /// infinite (rad or m, (n,)). The default of `model_free_m_bar` and `recommended_m_bar`.
    #[getter]
    fn default_configuration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match_n!(AnyModel, &self.0, m => vec_out(py, &m.default_configuration()))
    }
    /// Armature (reflected rotor inertia), kg·m², (n,).
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match_n!(AnyModel, &self.0, m => vec_out(py, m.armature()))
    }
    /// Gravity vector in the base frame, m/s², (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match_n!(AnyModel, &self.0, m => vec_out(py, m.gravity()))
    }
    /// Sum of the link masses, kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        match_n!(AnyModel, &self.0, m => m.total_mass())
    }
    /// Joint lower limits, rad, (n,).
    #[getter]
    fn q_min<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match_n!(AnyModel, &self.0, m => limits_out(py, m, |l| l.q_min))
    }
    /// Joint upper limits, rad, (n,).
    #[getter]
    fn q_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match_n!(AnyModel, &self.0, m => limits_out(py, m, |l| l.q_max))
    }
    /// Velocity limits, rad/s, (n,).
    #[getter]
    fn qd_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match_n!(AnyModel, &self.0, m => limits_out(py, m, |l| l.qd_max))
    }
    /// Torque limits, N·m, (n,).
    #[getter]
    fn tau_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match_n!(AnyModel, &self.0, m => limits_out(py, m, |l| l.tau_max))
    }
    /// A copy with another gravity vector (m/s², (3,)).
    fn with_gravity(&self, py: Python<'_>, gravity: &Bound<'_, PyAny>) -> PyResult<Self> {
        let g = vec_finite::<3>(gravity, "gravity")?;
        match_n!(AnyModel, &self.0, m => {
            let m = m.with_gravity(g);
            m.validate().map_err(|e| model_error(py, e.to_string()))?;
            Ok(Self(m.into()))
        })
    }
    /// A copy with another armature (kg·m², (n,), ≥ 0).
    fn with_armature(&self, py: Python<'_>, armature: &Bound<'_, PyAny>) -> PyResult<Self> {
        match_n!(AnyModel, &self.0, m => with_armature_n(py, m, armature))
    }
    fn __repr__(&self) -> String {
        format!("Model(nq={}, total_mass={:.3} kg)", self.0.n(), self.nq_mass())
    }
}

impl PyModel {
    fn nq_mass(&self) -> f64 {
        match_n!(AnyModel, &self.0, m => m.total_mass())
    }
}

/// Link and tool poses in the base frame from `forward_kinematics`: `links` (n, 4, 4) and
/// `tool` (4, 4) homogeneous transforms (m).
#[pyclass(name = "Poses", module = "mstfl", frozen)]
pub struct PyPoses {
    links: Vec<Matrix4<f64>>,
    tool: Matrix4<f64>,
}

#[pymethods]
impl PyPoses {
    /// Link frames ⁰Tᵢ, (n, 4, 4).
    #[getter]
    fn links<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        PyArray3::from_owned_array(py, Array3::from_shape_fn((self.links.len(), 4, 4), |(k, i, j)| self.links[k][(i, j)]))
    }
    /// Tool frame ⁰T_tool, (4, 4).
    #[getter]
    fn tool<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, &self.tool)
    }
    /// Tool position, m, (3,).
    #[getter]
    fn tool_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, &self.tool.fixed_view::<3, 1>(0, 3).into_owned())
    }
}

/// The SREx model (Table A2 DH rows, placeholder exoskeleton inertials, armature, Table A1
/// limits), with the arm segments of `subject` strapped on if given.
///
/// >>> m = srex(Subject.A)
/// >>> m.nq
/// 7
#[pyfunction]
#[pyo3(signature = (subject=None))]
pub fn srex(subject: Option<PySubject>) -> PyModel {
    srex_model::srex(&SrexParams { subject: subject.map(|s| s.0), ..SrexParams::default() }).into()
}

/// The simulator's start pose, rad: [−30°, 30°, 0°, 90°, 0°, 0°, 0°] (elbow at 90°).
#[pyfunction]
pub fn srex_home<'py>(py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
    vec_out(py, &srex_model::srex_home())
}

fn forward_kinematics_n<const N: usize>(m: &Model<f64, N>, q: &Bound<'_, PyAny>) -> PyResult<PyPoses> {
    let q = vec_finite::<N>(q, "q")?;
    let mut ws = Workspace::new();
    srex_model::forward_kinematics(m, &mut ws, &q);
    Ok(PyPoses { links: (0..N).map(|i| iso_out(ws.link_pose(i))).collect(), tool: iso_out(ws.tool_pose()) })
}

/// Forward kinematics: link and tool poses (Poses) at `q` (rad, (n,)).
#[pyfunction]
pub fn forward_kinematics(model: PyRef<'_, PyModel>, q: &Bound<'_, PyAny>) -> PyResult<PyPoses> {
    match_n!(AnyModel, &model.0, m => forward_kinematics_n(m, q))
}

/// `$name(model, args…)`: reads each argument as a finite `(n,)` vector named after it,
/// runs `srex_model::$name` on a fresh workspace and returns its result as an ndarray.
macro_rules! dynamics_fn {
    ($(#[$doc:meta])* $name:ident, $out:ident, $arr:ident, [$($arg:ident),*]) => {
        $(#[$doc])*
        #[pyfunction]
        pub fn $name<'py>(py: Python<'py>, model: PyRef<'py, PyModel>, $($arg: &Bound<'py, PyAny>),*) -> PyResult<Bound<'py, $arr<f64>>> {
            fn run<'py, const N: usize>(py: Python<'py>, m: &Model<f64, N>, $($arg: &Bound<'py, PyAny>),*) -> PyResult<Bound<'py, $arr<f64>>> {
                $( let $arg = vec_finite::<N>($arg, stringify!($arg))?; )*
                let mut ws = Workspace::new();
                Ok($out(py, &srex_model::$name(m, &mut ws, $(&$arg),*)))
            }
            match_n!(AnyModel, &model.0, m => run(py, m, $($arg),*))
        }
    };
}

dynamics_fn!(
    /// Geometric tool Jacobian (6, n), Pinocchio's LOCAL_WORLD_ALIGNED: rows 0–2 linear
    /// velocity (m/s per rad/s), rows 3–5 angular velocity, base-frame axes.
    tool_jacobian, mat_out, PyArray2, [q]
);
dynamics_fn!(
    /// J̇(q, q̇)q̇ of the tool Jacobian (same frame and rows), (6,): m/s² and rad/s².
    tool_jacobian_dot_qd, vec_out, PyArray1, [q, qd]
);
dynamics_fn!(
    /// Inverse dynamics (RNEA): τ = M(q)q̈ + C(q, q̇)q̇ + G(q), N·m, (n,).
    ///
    /// >>> import numpy as np
    /// >>> m = srex()
    /// >>> tau = rnea(m, srex_home(), np.zeros(7), np.zeros(7))
    /// >>> bool(np.allclose(tau, gravity(m, srex_home())))
    /// True
    rnea, vec_out, PyArray1, [q, qd, qdd]
);
dynamics_fn!(
    /// Gravity torque G(q), N·m, (n,).
    gravity, vec_out, PyArray1, [q]
);
dynamics_fn!(
    /// Nonlinear effects C(q, q̇)q̇ + G(q), N·m, (n,).
    nonlinear_effects, vec_out, PyArray1, [q, qd]
);
dynamics_fn!(
    /// Joint-space mass matrix M(q) (CRBA, with armature), kg·m², (n, n).
    crba, mat_out, PyArray2, [q]
);
dynamics_fn!(
    /// Forward dynamics (ABA): q̈ = M(q)⁻¹(τ − C(q, q̇)q̇ − G(q)), rad/s², (n,).
    aba, vec_out, PyArray1, [q, qd, tau]
);

fn forward_dynamics_crba_n<'py, const N: usize>(py: Python<'py>, m: &Model<f64, N>, q: &Bound<'py, PyAny>, qd: &Bound<'py, PyAny>, tau: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (q, qd, tau) = (vec_finite::<N>(q, "q")?, vec_finite::<N>(qd, "qd")?, vec_finite::<N>(tau, "tau")?);
    let mut ws = Workspace::new();
    match srex_model::forward_dynamics_crba(m, &mut ws, &q, &qd, &tau) {
        Some(a) => Ok(vec_out(py, &a)),
        None => Err(model_error(py, "forward_dynamics_crba: M(q) is not positive definite".into())),
    }
}

/// Forward dynamics through CRBA and a Cholesky solve (a cross-check of `aba`), rad/s², (n,).
/// Raises ModelError if M(q) is not positive definite.
#[pyfunction]
pub fn forward_dynamics_crba<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    q: &Bound<'py, PyAny>,
    qd: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    match_n!(AnyModel, &model.0, m => forward_dynamics_crba_n(py, m, q, qd, tau))
}

fn m_bar_n<'py, const N: usize>(py: Python<'py>, m: &Model<f64, N>, q: Option<&Bound<'py, PyAny>>, scale: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q = match q {
        Some(q) => vec_finite::<N>(q, "q")?,
        None => m.default_configuration(),
    };
    Ok(vec_out(py, &srex_model::model_free_m_bar(m, &q, scale)))
}

/// The model-free nominal's M̄ (srex-model `model_free_m_bar`): the diagonal of M₀(q) of
/// `model` times `scale` (kg·m², (n,)), at `q` (rad, (n,)); default: the robot's own
/// `default_configuration` (the middle of its limits). The SREx simulator evaluates it at
/// `srex_home()`: `ConstantInertia(model_free_m_bar(srex(), q=srex_home()))` is its default
/// model-free nominal. For another robot prefer `recommended_m_bar`.
#[pyfunction]
#[pyo3(signature = (model, scale=1.0, q=None))]
pub fn model_free_m_bar<'py>(py: Python<'py>, model: PyRef<'py, PyModel>, scale: f64, q: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(model_error(py, format!("scale: must be finite and > 0 (got {scale})")));
    }
    match_n!(AnyModel, &model.0, m => m_bar_n(py, m, q, scale))
}

fn recommended_n<'py, const N: usize>(py: Python<'py>, m: &Model<f64, N>, q: Option<&Bound<'py, PyAny>>, samples: usize, seed: u64) -> PyResult<Bound<'py, PyDict>>
where
    nalgebra::Const<N>: nalgebra::DimSub<nalgebra::U1>,
    nalgebra::DefaultAllocator: nalgebra::allocator::Allocator<nalgebra::DimDiff<nalgebra::Const<N>, nalgebra::U1>>,
{
    let q = q.map(|q| vec_finite::<N>(q, "q")).transpose()?;
    let r = py
        .detach(|| srex_model::recommended_m_bar(m, q.as_ref(), samples, seed))
        .ok_or_else(|| model_error(py, "recommended_m_bar: no sampled configuration gave a positive definite mass matrix".into()))?;
    let d = PyDict::new(py);
    d.set_item("m_bar", vec_out(py, &r.m_bar))?;
    d.set_item("diagonal", vec_out(py, &r.diagonal))?;
    d.set_item("scale", r.scale)?;
    d.set_item("radius", r.radius)?;
    d.set_item("radius_at_unit_scale", r.radius_at_unit_scale)?;
    d.set_item("samples", r.samples)?;
    Ok(d)
}

/// The recommended constant M̄ for the model-free nominal (srex-model `recommended_m_bar`):
/// `k* · diag M₀(q)` with the scale `k* = 2/(μ_min + μ_max)` that minimises the TDE spectral
/// radius `ρ(I − M⁻¹M̄)` over `samples` seeded configurations within the limits (plus `q`,
/// default the robot's own `default_configuration`). Returns a dict: `m_bar` (kg·m², (n,)),
/// `diagonal`, `scale`, `radius` (worst over the samples at `k*`; < 1: the TDE condition
/// holds on every sample), `radius_at_unit_scale`, `samples`.
#[pyfunction]
#[pyo3(signature = (model, q=None, samples=64, seed=0))]
pub fn recommended_m_bar<'py>(py: Python<'py>, model: PyRef<'py, PyModel>, q: Option<&Bound<'py, PyAny>>, #[pyo3(from_py_with = crate::ints::samples)] samples: usize, #[pyo3(from_py_with = crate::ints::seed)] seed: u64) -> PyResult<Bound<'py, PyDict>> {
    if samples == 0 || samples > 100_000 {
        return Err(model_error(py, format!("samples: must be in 1 ..= 100000 (got {samples})")));
    }
    match_n!(AnyModel, &model.0, m => recommended_n(py, m, q, samples, seed))
}
