//! The augmented system of eq. 30-31, assembled from named blocks: per axis a chain of SISO
//! blocks from the loop input `U` to the coil current (the paper's: sensor filter → "PID" of
//! eq. 27), and the AMB plant, connected by signal names ([`crate::statespace::connect`]).
//! With the paper's blocks and `X = (X_f, X_h, X_p)` this is
//!
//! ```text
//! A = [ A_f          0          0   ]   B_U = [ B_f ]   B_d = [ 0   ]   C = [ 0  0  P C_p ]
//!     [ B_h C_f      A_h        0   ]         [ 0   ]         [ 0   ]
//!     [ B_i D_h C_f  B_i C_h    A_p ]         [ 0   ]         [ B_d ]
//! ```
//!
//! (the `B_i D_h C_f` block is the lead-lag's feed-through, absent from the paper's garbled
//! print). `U` enters the first block of each axis; the loop is `U = −(C + K) X + v`
//! (docs/method.md §5): `K = 0` is PID alone, `K = [K_f, K_h, K_lq]` the LQ term. `P` orders the
//! sensor outputs by axis: axis k (AMB a, direction d) is fed by the sensor nearest to AMB a,
//! same direction.
//!
//! States are ordered stage by stage (all axes' measurement blocks, all controllers, all
//! actuation blocks, then the plant), so the paper's layout above is the default one; code that
//! needs a state finds it by name ([`Augmented::plant_states`], [`StateSpace::state_index`]).

use crate::control::{LeadLag, SensorFilter};
use crate::statespace::{connect, SignalKind, StateSpace, StateSpaceError};
use faer::Mat;

/// One controlled axis: an AMB's x or y, and the sensor signal that feeds it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Axis {
    /// e.g. `B2_x`
    pub name: String,
    /// The AMB of the axis (index into the rotor file's `[[amb]]` list) and its name.
    pub amb_index: usize,
    pub amb: String,
    pub sensor: String,
    /// The plant output of the sensor signal, e.g. `B1_x`.
    pub sensor_signal: String,
    /// Plant input index of the axis current, plant output index of its sensor.
    pub current_input: usize,
    pub sensor_output: usize,
}

/// The axes of an AMB plant built by [`crate::plant::rotor_plant`]: every `i_<AMB>_<d>` input,
/// paired with the output of the sensor nearest to that AMB.
pub fn axes(
    plant: &StateSpace,
    spec: &crate::input::RotorSpec,
) -> Result<Vec<Axis>, StateSpaceError> {
    let mut out = Vec::new();
    for (amb_index, a) in spec.ambs.iter().enumerate() {
        let sensor = spec
            .sensors
            .iter()
            .min_by(|p, q| (p.z - a.z).abs().total_cmp(&(q.z - a.z).abs()))
            .map(|s| s.name.clone())
            .unwrap_or_default();
        for d in ["x", "y"] {
            out.push(Axis {
                name: format!("{}_{d}", a.name),
                amb_index,
                amb: a.name.clone(),
                current_input: plant.input_index(&format!("i_{}_{d}", a.name))?,
                sensor_output: plant.output_index(&format!("{sensor}_{d}"))?,
                sensor: sensor.clone(),
                sensor_signal: format!("{sensor}_{d}"),
            });
        }
    }
    Ok(out)
}

/// The controller path of one axis: SISO blocks in series from the loop input `U` (a
/// displacement error, m: the loop feeds back `−y`, negative feedback) to the coil current (A).
///
/// `measurement` blocks take and give a displacement (m → m: sensor, anti-alias filter, sampler),
/// `controller` turns it into a current command (m → A: the paper's lead-lag, a PID, a transfer
/// function, any state space), `actuation` blocks take and give a current (A → A: amplifier,
/// delay). Any block may have states and a feed-through; signal and state names are the
/// builder's business (it renames inputs and outputs, and prefixes a state name with the axis
/// only where it would repeat).
#[derive(Clone, Debug)]
pub struct AxisPath {
    pub measurement: Vec<StateSpace>,
    pub controller: StateSpace,
    pub actuation: Vec<StateSpace>,
}

impl AxisPath {
    /// The paper's path (eq. 27-31): the sensor filter, then the lead-lag "PID".
    pub fn paper(
        axis: &str,
        filter: &SensorFilter,
        pid: &LeadLag,
    ) -> Result<AxisPath, StateSpaceError> {
        Ok(AxisPath {
            measurement: vec![filter.state_space(axis)?],
            controller: pid.state_space(axis)?,
            actuation: Vec::new(),
        })
    }

    /// The paper's path for every axis, one lead-lag per axis.
    pub fn paper_all(
        axes: &[Axis],
        filter: &SensorFilter,
        pids: &[LeadLag],
    ) -> Result<Vec<AxisPath>, StateSpaceError> {
        axes.iter()
            .zip(pids)
            .map(|(ax, pid)| AxisPath::paper(&ax.name, filter, pid))
            .collect()
    }

    /// The blocks of stage 0 (measurement), 1 (controller) or 2 (actuation).
    fn stage(&self, stage: usize) -> Vec<&StateSpace> {
        match stage {
            0 => self.measurement.iter().collect(),
            1 => vec![&self.controller],
            _ => self.actuation.iter().collect(),
        }
    }
}

/// The augmented open system (axis paths → plant).
#[derive(Clone, Debug)]
pub struct Augmented {
    /// The whole system: inputs `u_<axis>` (one per axis, into its path) then the plant's
    /// disturbance inputs; outputs `y_<axis>` (the axis sensor signal, m) then `i_cmd_<axis>` (the
    /// current into the plant, A).
    pub system: StateSpace,
    pub a: Mat<f64>,
    /// Controller inputs U (one per axis).
    pub b_u: Mat<f64>,
    /// Disturbance inputs of the plant: every plant input no axis drives (the `f_*` forces).
    pub b_d: Mat<f64>,
    pub disturbances: Vec<String>,
    /// Sensor outputs by axis.
    pub c: Mat<f64>,
    /// The plant current inputs of the axes (`B_i`, plant states × axes).
    pub b_i: Mat<f64>,
    /// The axis currents `i = C_i X + D_i U`.
    pub c_i: Mat<f64>,
    pub d_i: Mat<f64>,
    /// Indices of the plant states in `X`, in the plant's order.
    pub plant_states: Vec<usize>,
    pub states: Vec<String>,
}

/// SISO check of one block.
fn siso(block: &StateSpace, what: &str) -> Result<(), StateSpaceError> {
    if block.ninputs() == 1 && block.noutputs() == 1 {
        return Ok(());
    }
    Err(StateSpaceError::Dimension {
        matrix: format!("{what} D (a path block must be SISO)"),
        got_rows: block.noutputs(),
        got_cols: block.ninputs(),
        want_rows: 1,
        want_cols: 1,
    })
}

/// Sub-block of `m` on the rows and columns listed.
fn pick(m: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

impl Augmented {
    /// Eq. 30-31 with the paper's blocks: one sensor filter and one lead-lag per axis.
    pub fn new(
        plant: &StateSpace,
        axes: &[Axis],
        filter: &SensorFilter,
        pids: &[LeadLag],
    ) -> Result<Self, StateSpaceError> {
        Self::from_paths(plant, axes, &AxisPath::paper_all(axes, filter, pids)?)
    }

    /// Connects one path per axis to the plant by signal names: `u_<axis>` → path → plant input
    /// `i_<AMB>_<d>`; plant sensor output → `y_<axis>`.
    pub fn from_paths(
        plant: &StateSpace,
        axes: &[Axis],
        paths: &[AxisPath],
    ) -> Result<Self, StateSpaceError> {
        if paths.len() != axes.len() {
            return Err(StateSpaceError::Dimension {
                matrix: "axis paths".into(),
                got_rows: paths.len(),
                got_cols: 1,
                want_rows: axes.len(),
                want_cols: 1,
            });
        }
        let (mut named, mut connections) = named_path_blocks(plant, axes, paths)?;
        // The axis sensor signal, through a unit gain named `y_<axis>` (two axes may read the
        // same plant output).
        for ax in axes {
            let meas = StateSpace::gain(Mat::from_fn(1, 1, |_, _| 1.0))?
                .with_input_names(&[format!("meas_{}", ax.name)])?
                .with_output_names(&[format!("y_{}", ax.name)])?;
            named.push(meas);
            let sensor = &plant.outputs()[ax.sensor_output];
            connections.push((sensor.clone(), format!("meas_{}", ax.name)));
            let current = &plant.inputs()[ax.current_input];
            connections.push((format!("i_cmd_{}", ax.name), current.clone()));
        }
        named.push(plant.clone());
        let driven: Vec<usize> = axes.iter().map(|a| a.current_input).collect();
        let disturbances: Vec<String> = (0..plant.ninputs())
            .filter(|j| !driven.contains(j))
            .map(|j| plant.inputs()[j].clone())
            .collect();
        let mut ext_in: Vec<String> = axes.iter().map(|a| format!("u_{}", a.name)).collect();
        ext_in.extend(disturbances.iter().cloned());
        let mut ext_out: Vec<String> = axes.iter().map(|a| format!("y_{}", a.name)).collect();
        ext_out.extend(axes.iter().map(|a| format!("i_cmd_{}", a.name)));
        let conn: Vec<(&str, &str)> = connections
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        let system = connect(&named, &conn, &refs(&ext_in), &refs(&ext_out))?;
        Self::from_system(system, plant, axes, disturbances)
    }

    /// The augmented matrices of the connected `system`: its input and output groups picked
    /// (`u`, disturbances; `y`, `i_cmd`), the plant's states located in it.
    fn from_system(
        system: StateSpace,
        plant: &StateSpace,
        axes: &[Axis],
        disturbances: Vec<String>,
    ) -> Result<Self, StateSpaceError> {
        let n = system.nstates();
        let na = axes.len();
        let all: Vec<usize> = (0..n).collect();
        let u_cols: Vec<usize> = (0..na).collect();
        let d_cols: Vec<usize> = (na..system.ninputs()).collect();
        let y_rows: Vec<usize> = (0..na).collect();
        let i_rows: Vec<usize> = (na..2 * na).collect();
        let a = system.a().to_owned();
        let (b, c, d) = (
            system.b().to_owned(),
            system.c().to_owned(),
            system.d().to_owned(),
        );
        let plant_states: Vec<usize> = plant
            .states()
            .iter()
            .map(|s| system.state_index(s))
            .collect::<Result<_, _>>()?;
        let b_i = Mat::from_fn(plant.nstates(), na, |i, k| {
            plant.b()[(i, axes[k].current_input)]
        });
        Ok(Self {
            a,
            b_u: pick(&b, &all, &u_cols),
            b_d: pick(&b, &all, &d_cols),
            disturbances,
            c: pick(&c, &y_rows, &all),
            b_i,
            c_i: pick(&c, &i_rows, &all),
            d_i: pick(&d, &i_rows, &u_cols),
            plant_states,
            states: system.states().to_vec(),
            system,
        })
    }

    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of plant states.
    pub fn n_plant(&self) -> usize {
        self.plant_states.len()
    }

    /// Index of the state called `name` (e.g. a plant coordinate `q_x1`).
    pub fn state_index(&self, name: &str) -> Result<usize, StateSpaceError> {
        self.system.index_of(SignalKind::State, name)
    }

    /// The closed loop `A − B_U (C + K)` (K = None: PID alone).
    pub fn closed(&self, k: Option<&Mat<f64>>) -> Mat<f64> {
        let mut ck = self.c.clone();
        if let Some(k) = k {
            ck += k;
        }
        &self.a - &self.b_u * &ck
    }

    /// The closed loop `U = −(C + K) X` as a state space from the disturbance inputs to the axis
    /// sensor signals (names as in [`Augmented::system`]).
    pub fn closed_system(&self, k: Option<&Mat<f64>>) -> Result<StateSpace, StateSpaceError> {
        let na = self.c.nrows();
        let outputs: Vec<String> = self.system.outputs()[..na].to_vec();
        StateSpace::new(
            self.closed(k),
            self.b_d.clone(),
            self.c.clone(),
            Mat::zeros(na, self.b_d.ncols()),
            None,
        )?
        .with_state_names(&self.states)?
        .with_input_names(&self.disturbances)?
        .with_output_names(&outputs)
    }

    /// The PID-closed system with a given disturbance input and sensor output as a state space:
    /// input `disturbance`, outputs the axis sensor signals.
    pub fn disturbance_response(
        &self,
        k: Option<&Mat<f64>>,
        disturbance: usize,
    ) -> Result<StateSpace, StateSpaceError> {
        let b = self.b_d.subcols(disturbance, 1).to_owned();
        StateSpace::new(
            self.closed(k),
            b,
            self.c.clone(),
            Mat::zeros(self.c.nrows(), 1),
            None,
        )
    }
}

fn refs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn paths_len(p: &AxisPath) -> usize {
    p.measurement.len() + 1 + p.actuation.len()
}

/// Signal connections `(from output, to input)` by name.
type Connections = Vec<(String, String)>;

/// The blocks of every axis path, stage-major, named for their axis and place: block `j` of
/// axis `k` reads `<axis>.in<j>` and drives `<axis>.in<j+1>` (`<axis>.in0` is `u_<axis>`, the
/// last output `i_cmd_<axis>`), a state name shared with another block or the plant prefixed
/// `<axis>.<j>.`; with the connections of each path to itself.
fn named_path_blocks(
    plant: &StateSpace,
    axes: &[Axis],
    paths: &[AxisPath],
) -> Result<(Vec<StateSpace>, Connections), StateSpaceError> {
    // Every block, stage-major, with its axis and position in the path.
    let mut blocks: Vec<(usize, StateSpace)> = Vec::new();
    for stage in 0..3 {
        for (k, path) in paths.iter().enumerate() {
            for b in path.stage(stage) {
                siso(b, &format!("axis {} block", axes[k].name))?;
                blocks.push((k, b.clone()));
            }
        }
    }
    // Block j of the path of axis k has input `<axis>.in<j>` and output `<axis>.in<j+1>`:
    // the chain connects itself; `<axis>.in0` is `u_<axis>`, the last output `i_cmd_<axis>`.
    let mut position = vec![0usize; axes.len()];
    let mut named = Vec::with_capacity(blocks.len() + 1);
    let all_states: Vec<String> = blocks
        .iter()
        .flat_map(|(_, b)| b.states().iter().cloned())
        .chain(plant.states().iter().cloned())
        .collect();
    let repeated = |s: &String| all_states.iter().filter(|t| *t == s).count() > 1;
    let mut connections: Vec<(String, String)> = Vec::new();
    for (k, b) in &blocks {
        let ax = &axes[*k].name;
        let j = position[*k];
        position[*k] += 1;
        let last = j + 1 == paths_len(&paths[*k]);
        let input = if j == 0 {
            format!("u_{ax}")
        } else {
            format!("{ax}.in{j}")
        };
        let output = if last {
            format!("i_cmd_{ax}")
        } else {
            format!("{ax}.in{}", j + 1)
        };
        let states: Vec<String> = b
            .states()
            .iter()
            .map(|s| {
                if repeated(s) {
                    format!("{ax}.{j}.{s}")
                } else {
                    s.clone()
                }
            })
            .collect();
        if !last {
            connections.push((output.clone(), format!("{ax}.in{}", j + 1)));
        }
        named.push(
            b.clone()
                .with_state_names(&states)?
                .with_input_names(&[input])?
                .with_output_names(&[output])?,
        );
    }
    Ok((named, connections))
}
