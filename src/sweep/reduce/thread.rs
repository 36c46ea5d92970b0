//! `ThreadAcc`, the hot per-thread form of the sweep state: one per worker for the whole
//! sweep, folded one outer tuple at a time, finished into a mergeable [`Accum`].

use super::extreme::Ext;
use super::front::{column_of, Front, FrontPoint, FRONT_COLUMNS};
use super::hist::{small_int, FastHist, Histogram, HIST_BINS};
use super::lane::milli;
use super::layout::Layout;
use super::maps::{Binning, CountMap2, Map2};
use super::Accum;
use crate::physics::PoseVar;
use crate::sweep::grid::PoseGrid;
use crate::sweep::kernel::{OuterBuf, Status};
use crate::sweep::simd::{Body, SupportedIsa};

/// The pose counts of a sweep, as [`Accum`] reports them (`poses_*`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Counts {
    pub total: u64,
    pub interfering: u64,
    pub evaluated: u64,
    pub failed: u64,
    pub rollover: u64,
    pub liftoff: u64,
    pub longitudinal_slip: u64,
    pub lateral_skid: u64,
    pub stable_and_mobile: u64,
}

/// Per-thread hot state.
pub(crate) struct ThreadAcc {
    counts: Counts,
    pair_hits: Vec<u64>,
    wmin: [Ext; 4],
    wmax: [Ext; 4],
    mmin: Ext,
    mmax: Ext,
    rmin: Ext,
    rmax: Ext,
    lmin: Ext,
    latmin: Ext,
    rx_sum_mn: u128,
    hist_margin: Histogram,
    hist_rx: Histogram,
    hist_load: [Histogram; 4],
    /// Hot forms of: margin, rx, the four loads.
    fast: [FastHist; 6],
    front: Front,
    front_rx_step_n: f64,
    worst: Vec<f64>,
    slice_margin: Vec<f64>,
    slice_rx: Vec<f64>,
    roll: Vec<u64>,
    eval: Vec<u64>,
    covered: Vec<(u64, u64)>,
    // Geometry of the maps.
    t3_axis: usize,
    ext_axis: usize,
    n1: usize,
    /// Map binning: theta1, theta3, ext.
    b1: Binning,
    b3: Binning,
    be: Binning,
    slice_fixed: Vec<(usize, u32)>,
    idx: Vec<u32>,
    isa: SupportedIsa,
    /// Histogram slots of one lane, per histogram (the fused pass of `add_clean`).
    slot_rows: [Vec<u32>; 6],
    /// Pareto candidates of one outer tuple (theta1 indices).
    cand: Vec<u32>,
}

impl ThreadAcc {
    pub fn new(grid: &PoseGrid, layout: &Layout) -> ThreadAcc {
        let hm = Histogram::new(
            "stability margin (m)",
            layout.margin_range.0,
            layout.margin_range.1,
            HIST_BINS,
        );
        let hr = Histogram::new(
            "total rolling resistance (N)",
            layout.rx_range.0,
            layout.rx_range.1,
            HIST_BINS,
        );
        let hl: [Histogram; 4] = std::array::from_fn(|i| {
            Histogram::new(
                &format!("{} load (N)", crate::physics::WheelId::ALL[i].name()),
                layout.load_range[i].0,
                layout.load_range[i].1,
                HIST_BINS,
            )
        });
        let fast = [
            FastHist::new(&hm),
            FastHist::new(&hr),
            FastHist::new(&hl[0]),
            FastHist::new(&hl[1]),
            FastHist::new(&hl[2]),
            FastHist::new(&hl[3]),
        ];
        let (t3_axis, a3) = grid.outer_axis(PoseVar::Theta3).expect("theta3 axis");
        let (ext_axis, ae) = grid.outer_axis(PoseVar::Ext).expect("ext axis");
        let (n1, n3, ne) = (grid.n_theta1(), a3.values.len(), ae.values.len());
        let (b1, b3, be) = (
            Binning::new(n1, layout.map_max.0),
            Binning::new(n3, layout.map_max.1),
            Binning::new(ne, layout.map_max.1),
        );
        let slice_fixed = layout
            .slice
            .fixed
            .iter()
            .map(|(v, i)| (grid.outer_axis(*v).map(|a| a.0).unwrap_or(0), *i))
            .collect();
        ThreadAcc {
            counts: Counts::default(),
            pair_hits: vec![0; layout.n_pairs],
            wmin: [Ext::NONE_MIN; 4],
            wmax: [Ext::NONE_MAX; 4],
            mmin: Ext::NONE_MIN,
            mmax: Ext::NONE_MAX,
            rmin: Ext::NONE_MIN,
            rmax: Ext::NONE_MAX,
            lmin: Ext::NONE_MIN,
            latmin: Ext::NONE_MIN,
            rx_sum_mn: 0,
            hist_margin: hm,
            hist_rx: hr,
            hist_load: hl,
            fast,
            front: Front::new(layout.rx_hi / FRONT_COLUMNS as f64),
            front_rx_step_n: layout.rx_hi / FRONT_COLUMNS as f64,
            worst: vec![f64::INFINITY; b1.cells * b3.cells],
            slice_margin: vec![f64::NAN; b1.cells * b3.cells],
            slice_rx: vec![f64::NAN; b1.cells * b3.cells],
            roll: vec![0; b3.cells * be.cells],
            eval: vec![0; b3.cells * be.cells],
            covered: Vec::new(),
            t3_axis,
            ext_axis,
            n1,
            b1,
            b3,
            be,
            slice_fixed,
            idx: vec![0; grid.outer.len()],
            isa: layout.isa,
            slot_rows: std::array::from_fn(|_| Vec::with_capacity(n1 + 65)),
            cand: Vec::with_capacity(n1 + 1),
        }
    }

    /// Notes that outer tuples `[a, b)` were swept by this accumulator.
    pub fn cover(&mut self, a: u64, b: u64) {
        if let Some(last) = self.covered.last_mut() {
            if last.1 == a {
                last.1 = b;
                return;
            }
        }
        self.covered.push((a, b));
    }

    #[inline(always)]
    fn front_candidate(&mut self, rx: f64, margin: f64, index: u64) {
        self.front.insert(FrontPoint {
            rx_n: rx,
            margin_m: margin,
            index,
        });
    }

    /// Folds one outer tuple's results in.
    pub(crate) fn add(&mut self, grid: &PoseGrid, buf: &OuterBuf) {
        for &(p, c) in &buf.pair_hits {
            self.pair_hits[p] += c as u64;
        }
        grid.outer_indices(buf.outer_index, &mut self.idx);
        let i3 = self.idx[self.t3_axis] as usize;
        let ie = self.idx[self.ext_axis] as usize;
        let in_slice = self.slice_fixed.iter().all(|&(a, i)| self.idx[a] == i);
        if buf.clean {
            /// [`ThreadAcc::add_clean`] as a [`Body`], compiled for the accumulator's set.
            struct Clean<'t, 'b> {
                acc: &'t mut ThreadAcc,
                buf: &'b OuterBuf,
                at: (usize, usize, bool),
            }
            impl Body for Clean<'_, '_> {
                type Out = ();
                #[inline(always)]
                fn run(self) {
                    let (i3, ie, in_slice) = self.at;
                    self.acc.add_clean(self.buf, i3, ie, in_slice)
                }
            }
            let isa = self.isa;
            isa.run(Clean {
                acc: self,
                buf,
                at: (i3, ie, in_slice),
            });
        } else {
            self.add_each(buf, i3, ie, in_slice);
        }
    }

    /// The common case, every pose evaluated and in equilibrium: whole-array reductions.
    // max/min, not clamp, in the Pareto pre-filter: a NaN must stay in range.
    #[allow(clippy::manual_clamp)]
    #[inline(always)]
    fn add_clean(&mut self, buf: &OuterBuf, i3: usize, ie: usize, in_slice: bool) {
        let n1 = self.n1;
        let base = buf.outer_index * n1 as u64;
        let margin = &buf.margin_m[..n1];
        let rx = &buf.rx_n[..n1];
        let (lon, lat) = (&buf.longitudinal[..n1], &buf.lateral[..n1]);
        let [l0, l1, l2, l3] = &buf.load_n;
        let ld = [&l0[..n1], &l1[..n1], &l2[..n1], &l3[..n1]];
        self.counts.total += n1 as u64;
        self.counts.evaluated += n1 as u64;
        self.counts.liftoff += buf.contact[..n1].iter().filter(|&&c| c != 0b1111).count() as u64;
        let mut slots = std::mem::take(&mut self.slot_rows);
        for row in slots.iter_mut() {
            row.resize(n1, 0);
        }
        let cols: [&[f64]; 8] = [margin, rx, ld[0], ld[1], ld[2], ld[3], lon, lat];
        let (cx, row) = (self.b1.cells, self.b3.cell(i3));
        // One cell per theta1 (the worst-margin row is lowered in the pass), or binned after.
        let direct = self.b1.factor == 1;
        let worst: &mut [f64] = if direct {
            &mut self.worst[row * cx..(row + 1) * cx]
        } else {
            &mut []
        };
        let st = self.isa.lane_stats(&self.fast, &cols, &mut slots, worst);
        if !direct {
            let worst = &mut self.worst[row * cx..(row + 1) * cx];
            for (j, &m) in margin.iter().enumerate() {
                let a = &mut worst[self.b1.cell(j)];
                *a = a.min(m);
            }
        }
        let (lane_min, lane_max) = (st.min, st.max);
        // On a tie the smaller pose index wins (a worker's chunks come in increasing order,
        // but the rule does not depend on it).
        let lower = |e: &mut Ext, m: f64, xs: &[f64]| {
            // (An infinite m is no value: a lane of NaN, such as the lateral margin on level
            // ground.)
            if m < e.value || (m == e.value && base < e.index && m.is_finite()) {
                if let Some(j) = xs.iter().position(|&x| x == m) {
                    e.min(m, base + j as u64);
                }
            }
        };
        let raise = |e: &mut Ext, m: f64, xs: &[f64]| {
            if m > e.value || (m == e.value && base < e.index && m.is_finite()) {
                if let Some(j) = xs.iter().position(|&x| x == m) {
                    e.max(m, base + j as u64);
                }
            }
        };
        lower(&mut self.mmin, lane_min[0], cols[0]);
        raise(&mut self.mmax, lane_max[0], cols[0]);
        lower(&mut self.rmin, lane_min[1], cols[1]);
        raise(&mut self.rmax, lane_max[1], cols[1]);
        for w in 0..4 {
            lower(&mut self.wmin[w], lane_min[2 + w], cols[2 + w]);
            raise(&mut self.wmax[w], lane_max[2 + w], cols[2 + w]);
        }
        lower(&mut self.lmin, lane_min[6], cols[6]);
        lower(&mut self.latmin, lane_min[7], cols[7]);
        let isa = self.isa;
        for (h, row) in self.fast.iter_mut().zip(slots.iter_mut()) {
            h.add_runs(isa, row, n1);
        }
        self.slot_rows = slots;
        if in_slice {
            for (j, (&m, &r)) in margin.iter().zip(rx).enumerate() {
                self.slice_cell(row * cx + self.b1.cell(j), m, r);
            }
        }
        self.rx_sum_mn += st.milli as u128;
        self.counts.longitudinal_slip += st.slip;
        self.counts.lateral_skid += st.skid;
        self.counts.stable_and_mobile += st.fine;
        // Pareto: a pose of column c can change the front only with a margin of at least
        // gate[c], so when the lane's largest margin is under every gate of the columns its
        // R_x spans, no pose of it can (the common case once the front has formed). Otherwise
        // first the poses that pass the gate as it stands (branch-free, into a list), then
        // those in pose order through `insert`, which checks again against the gate as raised
        // by the earlier ones (gates only rise, so this admits exactly the poses a one-by-one
        // pass would).
        let (lane_rx_min, lane_rx_max, lane_margin_max) = (lane_min[1], lane_max[1], lane_max[0]);
        let (c_min, c_max) = (
            column_of(lane_rx_min, self.front.inv_step),
            column_of(lane_rx_max, self.front.inv_step),
        );
        let gate_min = self.front.gate[c_min..=c_max.max(c_min)]
            .iter()
            .fold(f64::INFINITY, |a, &g| if g < a { g } else { a });
        if lane_margin_max >= gate_min {
            let mut cand = std::mem::take(&mut self.cand);
            cand.resize(n1 + 1, 0);
            let mut nc = 0usize;
            {
                let (gate, inv) = (&self.front.gate[..FRONT_COLUMNS], self.front.inv_step);
                for j in 0..n1 {
                    let k =
                        small_int((rx[j] * inv).max(0.0).min((FRONT_COLUMNS - 1) as f64)) as usize;
                    cand[nc] = j as u32;
                    nc += (margin[j] >= gate[k & (FRONT_COLUMNS - 1)]) as usize;
                }
            }
            for &j in &cand[..nc] {
                let j = j as usize;
                self.front_candidate(rx[j], margin[j], base + j as u64);
            }
            self.cand = cand;
        }
        let cell = self.b3.cell(i3) + self.b3.cells * self.be.cell(ie);
        self.eval[cell] += n1 as u64;
    }

    /// A slice cell takes the least margin and the largest R_x of its poses (one pose, unless
    /// the cell holds several grid values).
    #[inline(always)]
    fn slice_cell(&mut self, cell: usize, margin: f64, rx: f64) {
        let (m, r) = (&mut self.slice_margin[cell], &mut self.slice_rx[cell]);
        *m = if m.is_nan() { margin } else { m.min(margin) };
        *r = if r.is_nan() { rx } else { r.max(rx) };
    }

    /// Pose by pose, for outer tuples with interference, failures or rollover.
    fn add_each(&mut self, buf: &OuterBuf, i3: usize, ie: usize, in_slice: bool) {
        let n1 = self.n1;
        let base = buf.outer_index * n1 as u64;
        let mut roll = 0u64;
        let mut eval = 0u64;
        self.counts.total += n1 as u64;
        for j in 0..n1 {
            let st = buf.status[j];
            if st == Status::Interfering {
                self.counts.interfering += 1;
                continue;
            }
            self.counts.evaluated += 1;
            if st == Status::Failed {
                self.counts.failed += 1;
                continue;
            }
            eval += 1;
            let index = base + j as u64;
            let margin = buf.margin_m[j];
            let rx = buf.rx_n[j];
            self.fast[0].add(margin, j);
            self.mmin.min(margin, index);
            self.mmax.max(margin, index);
            let cell = self.b3.cell(i3) * self.b1.cells + self.b1.cell(j);
            if margin < self.worst[cell] {
                self.worst[cell] = margin;
            }
            if in_slice {
                self.slice_cell(cell, margin, rx);
            }
            if buf.rollover[j] {
                self.counts.rollover += 1;
                roll += 1;
                continue;
            }
            if buf.contact[j] != 0b1111 {
                self.counts.liftoff += 1;
            }
            for w in 0..4 {
                let l = buf.load_n[w][j];
                self.wmin[w].min(l, index);
                self.wmax[w].max(l, index);
                self.fast[2 + w].add(l, j);
            }
            self.rmin.min(rx, index);
            self.rmax.max(rx, index);
            self.fast[1].add(rx, j);
            self.rx_sum_mn += milli(rx) as u128;
            let (lon, lat) = (buf.longitudinal[j], buf.lateral[j]);
            let lon_ok = !(lon < 1.0);
            let lat_ok = !(lat < 1.0);
            if !lon.is_nan() {
                self.lmin.min(lon, index);
            }
            if !lat.is_nan() {
                self.latmin.min(lat, index);
            }
            self.counts.longitudinal_slip += !lon_ok as u64;
            self.counts.lateral_skid += !lat_ok as u64;
            self.counts.stable_and_mobile += (lon_ok && lat_ok) as u64;
            self.front_candidate(rx, margin, index);
        }
        let cell = self.b3.cell(i3) + self.b3.cells * self.be.cell(ie);
        self.roll[cell] += roll;
        self.eval[cell] += eval;
    }

    /// The mergeable form.
    pub fn finish(self, grid: &PoseGrid, layout: &Layout) -> Accum {
        let fast = self.fast.clone();
        let opt = |v: Vec<f64>, inf: bool| -> Vec<Option<f64>> {
            v.into_iter()
                .map(|x| (!(x.is_nan() || (inf && x.is_infinite()))).then_some(x))
                .collect()
        };
        let slice_desc = layout
            .slice
            .fixed
            .iter()
            .map(|(v, i)| {
                let (_, a) = grid.outer_axis(*v).expect("axis");
                let x = a.values[*i as usize];
                let x = if v.is_angle() { x.to_degrees() } else { x };
                format!("{} = {x:.4}", v.field_name())
            })
            .collect::<Vec<_>>()
            .join(", ");
        let map = |q: &str, over: String, cells| Map2 {
            quantity: q.into(),
            x_var: PoseVar::Theta1,
            y_var: PoseVar::Theta3,
            nx: self.b1.cells,
            ny: self.b3.cells,
            x_bins: self.b1,
            y_bins: self.b3,
            over,
            cells,
        };
        Accum {
            grid_fingerprint: layout.fingerprint.clone(),
            covered: self.covered,
            poses_total: self.counts.total,
            poses_interfering: self.counts.interfering,
            poses_evaluated: self.counts.evaluated,
            poses_failed: self.counts.failed,
            poses_rollover: self.counts.rollover,
            poses_liftoff: self.counts.liftoff,
            poses_longitudinal_slip: self.counts.longitudinal_slip,
            poses_lateral_skid: self.counts.lateral_skid,
            poses_stable_and_mobile: self.counts.stable_and_mobile,
            pair_hits: self.pair_hits,
            wheel_min_load: self.wmin.map(Ext::out),
            wheel_max_load: self.wmax.map(Ext::out),
            margin_min: self.mmin.out(),
            margin_max: self.mmax.out(),
            rx_min: self.rmin.out(),
            rx_max: self.rmax.out(),
            longitudinal_min: self.lmin.out(),
            lateral_min: self.latmin.out(),
            rx_sum_mn: self.rx_sum_mn,
            hist_margin: fast[0].clone().into_histogram(self.hist_margin),
            hist_rx: fast[1].clone().into_histogram(self.hist_rx),
            hist_load: {
                let [a, b, c, d] = self.hist_load;
                [
                    fast[2].clone().into_histogram(a),
                    fast[3].clone().into_histogram(b),
                    fast[4].clone().into_histogram(c),
                    fast[5].clone().into_histogram(d),
                ]
            },
            front_rx_step_n: self.front_rx_step_n,
            front: self.front.points(),
            worst_margin: map(
                "worst stability margin (m)",
                "min over the other variables".into(),
                opt(self.worst, true),
            ),
            slice_margin: map(
                "stability margin (m)",
                format!("at {slice_desc}"),
                opt(self.slice_margin, false),
            ),
            slice_rx: map(
                "total rolling resistance (N)",
                format!("at {slice_desc}"),
                opt(self.slice_rx, false),
            ),
            rollover_map: CountMap2 {
                x_var: PoseVar::Theta3,
                y_var: PoseVar::Ext,
                nx: self.b3.cells,
                ny: self.be.cells,
                x_bins: self.b3,
                y_bins: self.be,
                rollover: self.roll,
                evaluated: self.eval,
            },
            slice: layout.slice.clone(),
        }
    }
}
