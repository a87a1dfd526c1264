//! A rectangular Kirchhoff plate with piezoelectric patch actuators, by
//! conforming Bogner–Fox–Schmit (BFS) finite elements.
//!
//! The plate spans 0 ≤ x ≤ a, 0 ≤ y ≤ b, thickness h, bending stiffness
//! D = E h³ / (12 (1 − ν²)). An nx × ny grid of equal rectangles; node (i, j)
//! (0 ≤ i ≤ nx, 0 ≤ j ≤ ny) is number j·(nx + 1) + i and carries
//! (w, ∂w/∂x, ∂w/∂y, ∂²w/∂x∂y), global DOF 4·node + k in that order. The
//! element's shape functions are products Hₚ(x) H_q(y) of the Hermite cubics,
//! so w and its first derivatives are continuous across element edges (a
//! conforming element: the stiffness is an upper bound and the frequencies
//! converge from above), with
//!
//! ```text
//!   Kₑ = ∫ D [w,xx² + w,yy² + 2ν w,xx w,yy + 2(1 − ν) w,xy²] dA   (as a quadratic form),
//!   Mₑ = ρ h ∫ N Nᵀ dA   (consistent mass),
//! ```
//!
//! integrated exactly by 4 × 4 Gauss points (the integrands are of degree 6
//! in each direction).
//!
//! **Edges.** x0 is the edge x = 0, x1 x = a, y0 y = 0, y1 y = b. A simply
//! supported edge holds w and its tangential derivative (∂w/∂y on x0 and x1),
//! a clamped edge all four DOFs of its nodes (w, both slopes and the twist),
//! a free edge nothing. The model lives on the remaining DOFs, in global order.
//!
//! **Actuators** (pin-force model): location j·nx + i + 1 is a patch bonded
//! over element (i, j). At voltage V it applies the uniform bending moments
//! Mₓ = M_y = c·V over its element, c = E_p d31 (h + t_p) / (2 (1 − ν_p))
//! (N·m/m per V), whose virtual work δW = ∫ (Mₓ δw,xx + M_y δw,yy) dA gives
//! the load vector c ∫ (N,xx + N,yy) dA (docs/conventions.md). The patch's
//! mass and stiffness are neglected, as for the beam.

use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::fe::{FeDamping, FeModelSpec, MassMatrix};
use crate::model::{BuiltModel, ModelKind, PlateLayout, PointLoad};
use crate::{PlantError, Result, RigidBodyModes};

/// Most elements along either side of a plate.
pub const MAX_PLATE_ELEMENTS: usize = 1000;

/// Most patch sites (elements) of a plate whose model is built: the input
/// matrix is dense, DOFs × sites.
pub const MAX_PLATE_SITES: usize = 10_000;

/// How one edge of the plate is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Edge {
    /// w, both slopes and the twist held.
    Clamped,
    /// w and its tangential derivative held.
    SimplySupported,
    /// Nothing held.
    Free,
}

impl Edge {
    /// The word used in the config.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Clamped => "clamped",
            Self::SimplySupported => "simply_supported",
            Self::Free => "free",
        }
    }

    /// Whether this edge holds node DOF k (0 w, 1 w,x, 2 w,y, 3 w,xy) when
    /// `tangential` is the DOF of the derivative along the edge.
    fn holds(self, k: usize, tangential: usize) -> bool {
        match self {
            Self::Clamped => true,
            Self::SimplySupported => k == 0 || k == tangential,
            Self::Free => false,
        }
    }
}

/// The four edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Edges {
    /// The edge x = 0.
    pub x0: Edge,
    /// The edge x = a.
    pub x1: Edge,
    /// The edge y = 0.
    pub y0: Edge,
    /// The edge y = b.
    pub y1: Edge,
}

impl Edges {
    /// The same on all four edges.
    pub fn all(edge: Edge) -> Self {
        Self {
            x0: edge,
            x1: edge,
            y0: edge,
            y1: edge,
        }
    }
}

/// A piezoelectric patch, the same at every site (it covers its element).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatePatch {
    /// E_p (Pa), > 0.
    pub youngs_modulus: f64,
    /// ν_p, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// d31 (m/V), nonzero, either sign.
    pub d31: f64,
    /// t_p (m), > 0.
    pub thickness: f64,
}

/// A uniform rectangular Kirchhoff plate with one candidate patch per element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plate {
    /// a (m), > 0.
    pub length_x: f64,
    /// b (m), > 0.
    pub length_y: f64,
    /// h (m), > 0.
    pub thickness: f64,
    /// E (Pa), > 0.
    pub youngs_modulus: f64,
    /// ν, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// ρ (kg/m³), > 0.
    pub density: f64,
    /// How the edges are held.
    pub edges: Edges,
    /// [nx, ny], each 1 … [`MAX_PLATE_ELEMENTS`].
    pub elements: [usize; 2],
    /// The patch actuator.
    pub patch: PlatePatch,
}

/// A plate's sparse FE matrices on its free DOFs, and its layout.
#[derive(Debug, Clone)]
pub struct PlateMatrices {
    /// M on the free DOFs, full storage.
    pub mass: SparseColMat<usize, f64>,
    /// K on the free DOFs, full storage.
    pub stiffness: SparseColMat<usize, f64>,
    /// Global DOF (4·node + k) of each free DOF, ascending.
    pub free_dofs: Vec<usize>,
}

/// 4-point Gauss–Legendre on [0, 1]: (point, weight).
const GAUSS: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

/// The Hermite cubics on an element of length h at ξ ∈ [0, 1], and their
/// first and second x-derivatives: [H₁ (value at 0), H₂ (slope at 0),
/// H₃ (value at 1), H₄ (slope at 1)].
fn hermite(h: f64, s: f64) -> [[f64; 4]; 3] {
    let (s2, s3) = (s * s, s * s * s);
    [
        [
            1.0 - 3.0 * s2 + 2.0 * s3,
            h * (s - 2.0 * s2 + s3),
            3.0 * s2 - 2.0 * s3,
            h * (s3 - s2),
        ],
        [
            (6.0 * s2 - 6.0 * s) / h,
            1.0 - 4.0 * s + 3.0 * s2,
            (6.0 * s - 6.0 * s2) / h,
            3.0 * s2 - 2.0 * s,
        ],
        [
            (12.0 * s - 6.0) / (h * h),
            (6.0 * s - 4.0) / h,
            (6.0 - 12.0 * s) / (h * h),
            (6.0 * s - 2.0) / h,
        ],
    ]
}

/// The 1-D functions (x and y) of local DOF a = 4c + k: corner c counter-
/// clockwise from (0, 0), k as the node's DOFs.
fn factors(a: usize) -> (usize, usize) {
    let (c, k) = (a / 4, a % 4);
    let (cx, cy) = [(0, 0), (1, 0), (1, 1), (0, 1)][c];
    let (sx, sy) = [(0, 0), (1, 0), (0, 1), (1, 1)][k];
    (2 * cx + sx, 2 * cy + sy)
}

/// One element's matrices: stiffness (per D), mass (per ρh), and the
/// patch's ∫ (N,xx + N,yy) dA.
struct Element {
    stiffness: [[f64; 16]; 16],
    mass: [[f64; 16]; 16],
    load: [f64; 16],
}

fn element(hx: f64, hy: f64, nu: f64) -> Element {
    let mut e = Element {
        stiffness: [[0.0; 16]; 16],
        mass: [[0.0; 16]; 16],
        load: [0.0; 16],
    };
    let f: [(usize, usize); 16] = std::array::from_fn(factors);
    for &(sx, wx) in &GAUSS {
        let hxs = hermite(hx, sx);
        for &(sy, wy) in &GAUSS {
            let hys = hermite(hy, sy);
            let w = wx * wy * hx * hy;
            let n: [f64; 16] = std::array::from_fn(|a| hxs[0][f[a].0] * hys[0][f[a].1]);
            let nxx: [f64; 16] = std::array::from_fn(|a| hxs[2][f[a].0] * hys[0][f[a].1]);
            let nyy: [f64; 16] = std::array::from_fn(|a| hxs[0][f[a].0] * hys[2][f[a].1]);
            let nxy: [f64; 16] = std::array::from_fn(|a| hxs[1][f[a].0] * hys[1][f[a].1]);
            for a in 0..16 {
                e.load[a] += w * (nxx[a] + nyy[a]);
                for b in 0..16 {
                    // Symmetric in (a, b) term by term, so Kₑ is exactly symmetric.
                    e.stiffness[a][b] += w
                        * (nxx[a] * nxx[b]
                            + nyy[a] * nyy[b]
                            + nu * (nxx[a] * nyy[b] + nyy[a] * nxx[b])
                            + 2.0 * (1.0 - nu) * nxy[a] * nxy[b]);
                    e.mass[a][b] += w * n[a] * n[b];
                }
            }
        }
    }
    e
}

impl Plate {
    /// Checks every field; the error names it as the config spells it.
    pub fn validate(&self) -> Result<()> {
        crate::error::check_positive(&[
            ("length_x", self.length_x),
            ("length_y", self.length_y),
            ("thickness", self.thickness),
            ("youngs_modulus", self.youngs_modulus),
            ("density", self.density),
            ("patch.youngs_modulus", self.patch.youngs_modulus),
            ("patch.thickness", self.patch.thickness),
        ])?;
        for (field, value) in [
            ("poisson_ratio", self.poisson_ratio),
            ("patch.poisson_ratio", self.patch.poisson_ratio),
        ] {
            if !(value.is_finite() && value > -1.0 && value < 0.5) {
                return Err(PlantError::Value {
                    field,
                    rule: "must be in (−1, 0.5)",
                    value,
                });
            }
        }
        if !(self.patch.d31.is_finite() && self.patch.d31 != 0.0) {
            return Err(PlantError::Value {
                field: "patch.d31",
                rule: "must be finite and nonzero",
                value: self.patch.d31,
            });
        }
        for (i, &n) in self.elements.iter().enumerate() {
            if !(1..=MAX_PLATE_ELEMENTS).contains(&n) {
                return Err(PlantError::Parameter {
                    field: "elements",
                    index: i,
                    rule: "must be between 1 and 1000",
                    value: n as f64,
                });
            }
        }
        Ok(())
    }

    /// D = E h³ / (12 (1 − ν²)) (N·m).
    pub fn bending_stiffness(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus * self.thickness.powi(3) / (12.0 * (1.0 - nu * nu))
    }

    /// The patch moment per volt c = E_p d31 (h + t_p) / (2 (1 − ν_p)) (N·m/m per V).
    pub fn patch_constant(&self) -> f64 {
        let p = &self.patch;
        p.youngs_modulus * p.d31 * (self.thickness + p.thickness) / (2.0 * (1.0 - p.poisson_ratio))
    }

    /// Nodes along x and y, (nx + 1, ny + 1).
    fn node_grid(&self) -> (usize, usize) {
        (self.elements[0] + 1, self.elements[1] + 1)
    }

    /// Whether an edge holds DOF k of node (i, j).
    fn held(&self, i: usize, j: usize, k: usize) -> bool {
        let [nx, ny] = self.elements;
        let e = &self.edges;
        (i == 0 && e.x0.holds(k, 2))
            || (i == nx && e.x1.holds(k, 2))
            || (j == 0 && e.y0.holds(k, 1))
            || (j == ny && e.y1.holds(k, 1))
    }

    /// The global DOF (4·node + k) of each free DOF, ascending.
    pub fn free_dofs(&self) -> Vec<usize> {
        let (px, py) = self.node_grid();
        (0..4 * px * py)
            .filter(|&g| {
                let (node, k) = (g / 4, g % 4);
                !self.held(node % px, node / px, k)
            })
            .collect()
    }

    /// The element (i, j)'s 16 global DOFs, local order.
    fn element_dofs(&self, i: usize, j: usize) -> [usize; 16] {
        let px = self.elements[0] + 1;
        let corners = [
            j * px + i,
            j * px + i + 1,
            (j + 1) * px + i + 1,
            (j + 1) * px + i,
        ];
        std::array::from_fn(|a| 4 * corners[a / 4] + a % 4)
    }

    /// Sparse M and K on the free DOFs (validates first).
    pub fn assemble(&self) -> Result<PlateMatrices> {
        self.validate()?;
        let [nx, ny] = self.elements;
        let (hx, hy) = (self.length_x / nx as f64, self.length_y / ny as f64);
        let free_dofs = self.free_dofs();
        let (px, py) = self.node_grid();
        let mut map = vec![usize::MAX; 4 * px * py];
        for (i, &g) in free_dofs.iter().enumerate() {
            map[g] = i;
        }
        let el = element(hx, hy, self.poisson_ratio);
        let (d, rho_h) = (self.bending_stiffness(), self.density * self.thickness);
        let mut k = Vec::with_capacity(256 * nx * ny);
        let mut m = Vec::with_capacity(256 * nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let dofs = self.element_dofs(i, j).map(|g| map[g]);
                for (a, &r) in dofs.iter().enumerate() {
                    if r == usize::MAX {
                        continue;
                    }
                    for (b, &c) in dofs.iter().enumerate() {
                        if c != usize::MAX {
                            k.push(Triplet::new(r, c, d * el.stiffness[a][b]));
                            m.push(Triplet::new(r, c, rho_h * el.mass[a][b]));
                        }
                    }
                }
            }
        }
        let n = free_dofs.len();
        let build = |field, t: &[Triplet<usize, usize, f64>]| {
            let a =
                SparseColMat::try_new_from_triplets(n, n, t).map_err(|_| PlantError::Matrix {
                    field,
                    rule: "out of memory assembling the plate".into(),
                })?;
            if a.val().iter().any(|v| !v.is_finite()) {
                return Err(PlantError::Matrix {
                    field,
                    rule: "overflows: the plate's parameters are beyond double range".into(),
                });
            }
            Ok(a)
        };
        Ok(PlateMatrices {
            stiffness: build("stiffness", &k)?,
            mass: build("mass", &m)?,
            free_dofs,
        })
    }

    /// The input matrix F (free DOFs × sites): column j·nx + i the patch
    /// load of element (i, j) per volt.
    pub fn influence(&self, free_dofs: &[usize]) -> Result<Mat<f64>> {
        let [nx, ny] = self.elements;
        if nx * ny > MAX_PLATE_SITES {
            return Err(PlantError::Value {
                field: "elements",
                rule: "must give at most 10000 patch sites (elements) for a study",
                value: (nx * ny) as f64,
            });
        }
        let (hx, hy) = (self.length_x / nx as f64, self.length_y / ny as f64);
        let load = element(hx, hy, self.poisson_ratio).load;
        let c = self.patch_constant();
        let mut map = vec![usize::MAX; free_dofs.last().map_or(0, |g| g + 1)];
        for (i, &g) in free_dofs.iter().enumerate() {
            map[g] = i;
        }
        let mut f = Mat::zeros(free_dofs.len(), nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                for (a, g) in self.element_dofs(i, j).into_iter().enumerate() {
                    if let Some(&r) = map.get(g).filter(|&&r| r != usize::MAX) {
                        f[(r, j * nx + i)] = c * load[a];
                    }
                }
            }
        }
        Ok(f)
    }

    /// The plate's modal [`Model`](crate::Model) (kind `plate`, outputs
    /// `w(node …)` at the nodes whose w no edge holds, with its
    /// [`PlateLayout`]): the `modes` lowest modes by the FE model builder
    /// ([`FeModelSpec`]: dense up to its limit, else shift-invert Lanczos),
    /// damped by `damping_ratio`; with a `load` at a node, the static
    /// deflection projected on the kept modes. A plate no edge holds against
    /// rigid motion (all free, or one simply supported edge) has rigid-body
    /// modes, kept or excluded by `rigid_body_modes`.
    ///
    /// Errors name the field: the plate's, `modes`, `damping_ratio`,
    /// `static_load.node` (no such node, or one an edge holds), `static_load`.
    pub fn model(
        &self,
        modes: usize,
        damping_ratio: Vec<f64>,
        load: Option<PointLoad>,
        rigid_body_modes: RigidBodyModes,
    ) -> Result<BuiltModel> {
        let fe = self.assemble()?;
        let influence = self.influence(&fe.free_dofs)?;
        let (displacement_dofs, displacement_nodes): (Vec<usize>, Vec<usize>) = fe
            .free_dofs
            .iter()
            .enumerate()
            .filter(|(_, &g)| g % 4 == 0)
            .map(|(i, &g)| (i + 1, g / 4))
            .unzip();
        let static_load = match load {
            None => None,
            Some(l) => {
                let (px, py) = self.node_grid();
                let field = "static_load.node";
                if l.at >= px * py {
                    return Err(PlantError::NotIn {
                        field,
                        index: None,
                        what: "node",
                        first: 0,
                        last: px * py - 1,
                        got: l.at,
                    });
                }
                let Some(at) = displacement_nodes.iter().position(|&n| n == l.at) else {
                    return Err(PlantError::HeldNode { field, node: l.at });
                };
                Some(PointLoad {
                    at: displacement_dofs[at],
                    force: l.force,
                })
            }
        };
        let mass = MassMatrix::new(fe.mass.as_ref())?;
        let mut built = FeModelSpec {
            mass,
            stiffness: fe.stiffness.as_ref(),
            influence: influence.as_ref(),
            damping: FeDamping::Ratios(damping_ratio),
            modes: Some(modes),
            displacement_dofs: Some(&displacement_dofs),
            static_load,
            rigid_body_modes,
        }
        .build()?;
        let model = &mut built.model;
        model.kind = ModelKind::Plate;
        model.displacement_labels = displacement_nodes
            .iter()
            .map(|n| format!("w(node {n})"))
            .collect();
        model.plate = Some(PlateLayout {
            length_x: self.length_x,
            length_y: self.length_y,
            elements: self.elements,
            edges: [self.edges.x0, self.edges.x1, self.edges.y0, self.edges.y1]
                .map(|e| e.as_str().to_string()),
            displacement_nodes,
        });
        Ok(built)
    }
}
