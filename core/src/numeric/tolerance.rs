//! Every numerical tolerance and resolution of the core — model, analysis, simulation — named, in
//! one place.
//!
//! Tests assert against these same constants, so tightening one tightens its check.

/// Relative tolerance to which root finders refine a parameter value or a frequency
/// (imaginary-axis crossings, critical values, margins' crossover frequencies).
pub const ROOT_REL: f64 = 1e-12;

/// Onset temperatures are located to this, K (other critical values to `ROOT_REL`): found on the
/// poles, then polished on the Hurwitz determinant (200 random engines against an independent
/// bisection: within it).
pub const CRITICAL_ABS_K: f64 = 1e-9;

/// What a reported crossover must satisfy: `| |L(jw)| - 1 |` or `|Im L(jw)| / |L(jw)|` below this.
pub const CROSSOVER_RESIDUAL: f64 = 1e-9;

/// A reported imaginary-axis crossing of the root locus is located to this relative accuracy
/// in the swept parameter.
pub const CROSSING_PARAM_REL: f64 = 1e-9;

/// How far inside the model's domain (T_h above T_k) a searched range or a clipped sweep starts:
/// this fraction of the other side's temperature.
pub const SIDES_MARGIN_REL: f64 = 1e-9;

/// Iteration cap for any bracketing root finder (Brent halves at worst: 200 steps is far past f64).
pub const ROOT_MAX_ITER: usize = 200;

/// Two crossover frequencies closer than this fraction of the larger are one crossover.
pub const CROSSOVER_DEDUP_REL: f64 = 1e-9;

/// Two loop-gain scalings K of phase crossovers closer than this fraction are one.
pub const GAIN_DEDUP_REL: f64 = 1e-12;

/// A gain interval's end belongs to a phase crossover when their dB differ by less than this.
pub const INTERVAL_MATCH_DB: f64 = 1e-9;

/// A crossover estimate is polished by Brent's method in the first of these brackets (relative
/// half-widths around it) across which the residual changes sign.
pub const POLISH_BRACKETS_REL: [f64; 3] = [1e-8, 1e-6, 1e-4];

/// Golden-section steps refining the vector margin between two grid samples (each keeps 0.618 of
/// the bracket: 80 steps are past double precision).
pub const VECTOR_MARGIN_ITER: usize = 80;

/// Samples of the grid the vector margin starts from.
pub const VECTOR_MARGIN_GRID: usize = 400;

/// The frequency band, rad/s, of an open loop with no pole or zero off the origin to set one.
pub const DEFAULT_BAND_RAD_S: (f64, f64) = (1e-2, 1e2);

/// The Bode phase from the sample-to-sample steps is replaced by the exact one when they differ by
/// more than this at an anchor, rad.
pub const PHASE_ANCHOR_TOL_RAD: f64 = 1e-6;

/// The Nyquist grid is extended by decades beyond the band until |L| is below this …
pub const NYQUIST_TAIL_MAG: f64 = 1e-9;

/// … or this many decades past the band.
pub const NYQUIST_TAIL_DECADES: i32 = 12;

/// Two poles are a conjugate pair when one is the other's mirror to this fraction of its size.
pub const CONJUGATE_REL: f64 = 1e-6;

/// Diagonal balancing (Parlett–Reinsch) of the state matrix before its eigenvalues: sweeps at most.
pub const BALANCE_MAX_ITER: usize = 20;

/// Root locus refinement: a step is bisected at most this deep.
pub const LOCUS_MAX_DEPTH: u32 = 12;

/// A critical-value search from zero starts its log grid at this fraction of the range's end.
pub const CRITICAL_GRID_FLOOR_REL: f64 = 1e-8;

/// Iteration cap for the QR iteration behind every eigenvalue computation.
pub const EIGEN_MAX_ITER: usize = 10_000;

/// A polynomial root whose imaginary part is below this fraction of its magnitude is taken as real
/// (used when the real roots of the crossover polynomials are read off their companion matrix, and
/// when a locus tells a real pole's crossing from a conjugate pair's lower member).
pub const REAL_ROOT_IMAG_REL: f64 = 1e-6;

/// A pole is on the imaginary axis (neither running nor decaying) when |Re| is below this fraction
/// of its magnitude; such a configuration is flagged as marginal.
pub const AXIS_REL: f64 = 1e-10;

/// A loaded machine's crossing located on its Hurwitz determinant Δ_{n−1} is taken when the
/// leading pole there has |Re| below this fraction of its magnitude: a pair on the axis to the
/// eigenvalues' rounding, not two real poles ±r (which zero Δ_{n−1} too, at |Re| = |s|).
pub const CROSSING_CHECK_REL: f64 = 1e-6;

/// Largest phase step of 1 + L(jw) between two Nyquist samples before the interval is bisected.
pub const NYQUIST_MAX_STEP_RAD: f64 = 0.25;

/// Bisection depth limit for the Nyquist sampling; reaching it flags the count as unreliable.
pub const NYQUIST_MAX_DEPTH: u32 = 40;

/// Bisections allowed in all of one Nyquist count; running out flags the count as unreliable.
pub const NYQUIST_MAX_BISECTIONS: usize = 20_000;

/// The winding number must lie this close to an integer to be trusted.
pub const WINDING_INTEGER_TOL: f64 = 1e-3;

/// Root locus refinement: a step is bisected while some pole moves by more than this fraction of
/// the larger of its own magnitude and the spread of the poles.
pub const LOCUS_MAX_STEP_REL: f64 = 0.04;

/// Root locus refinement: at most this many extra points per requested point.
pub const LOCUS_REFINE_BUDGET: usize = 3;

/// Number of samples of a parameter range when bracketing a critical value.
pub const CRITICAL_GRID: usize = 96;

/// The matched load: samples of the load's main field over its range before the best is refined.
pub const MATCH_SCAN_POINTS: usize = 32;

/// The matched load: the golden-section search stops at this fraction of its bracket (the power
/// is flat at its maximum, so the value is known to about the square root of rounding anyway).
pub const MATCH_REL: f64 = 1e-7;

/// The golden-section search: iterations at most (each cuts the bracket by 0.618).
pub const GOLDEN_MAX_ITER: usize = 200;

/// Frequency grid of the Bode plot spans from this fraction of the smallest pole/zero magnitude
/// to this multiple of the largest.
pub const BODE_DECADES_MARGIN: f64 = 1.0;

/// Default number of Bode samples.
pub const BODE_POINTS: usize = 1000;

/// Default number of Nyquist samples on the positive-frequency branch (before refinement).
pub const NYQUIST_POINTS: usize = 400;

/// Any magnitude of a state-matrix entry or polynomial coefficient beyond this, after scaling,
/// makes the input numerically ill-conditioned.
pub const ILL_CONDITIONED: f64 = 1e150;

/// Aberth–Ehrlich iteration stops when every correction is below this fraction of its root.
pub const ABERTH_REL: f64 = 1e-13;

/// Aberth–Ehrlich iteration cap; past it the roots are recomputed from the state matrix.
pub const ABERTH_MAX_ITER: usize = 60;

/// Aberth–Ehrlich iteration cap from a cold start (guesses on a circle).
pub const ABERTH_COLD_MAX_ITER: usize = 500;

/// A Routh-array entry below this fraction of the terms it is the difference of counts as zero,
/// and the running/stalled question goes to the poles instead.
pub const ROUTH_REL: f64 = 1e-9;

/// The Bode phase is checked against its exact factor-by-factor value every this many samples.
pub const PHASE_ANCHOR_EVERY: usize = 16;

/// A conjugate pair whose imaginary part falls below this fraction of its magnitude is about to
/// split into two real roots: the sweep leaves the pair iteration for the full one.
pub const PAIR_SPLIT_REL: f64 = 1e-6;

/// Nonlinear simulation: relative tolerance of the adaptive Dormand–Prince integrator.
pub const SIM_RTOL: f64 = 1e-9;

/// Nonlinear simulation: absolute tolerance, in the integrator's scaled units (positions in stop
/// widths, velocities in stop widths per radian, energies in m_p·(stop·ω)²).
pub const SIM_ATOL: f64 = 1e-12;

/// Nonlinear simulation: cap on accepted steps per run (a run past it is reported, not truncated).
pub const SIM_MAX_STEPS: u32 = 1_000_000;

/// Nonlinear simulation: cap on the samples kept internally (the user's grid subdivided for the
/// start-up and cycle measurements), which bounds a run's memory.
pub const SIM_MAX_SAMPLES: usize = 200_000;

/// Nonlinear simulation: cap on accepted steps over all the runs of one load sweep.
pub const SWEEP_MAX_STEPS: u64 = 5_000_000;

/// Start-up measurement: the linear regime ends where the displacer first exceeds this fraction of
/// its stop (the Schmidt pressure's curvature changes growth and frequency by about its square).
pub const STARTUP_LINEAR_FRACTION: f64 = 0.02;

/// Start-up measurement: the faster modes are waited out for this many of their e-folding times.
pub const STARTUP_SETTLE_EFOLDS: f64 = 12.0;

/// A limit cycle has converged when amplitude and period change by less than this fraction from
/// one cycle to the next.
pub const LIMIT_CYCLE_REL: f64 = 1e-3;

/// The energy balance over the last cycle (indicated work against load, losses and the change of
/// stored energy) must close to this fraction of the largest of those terms (b10b: about 1e-9;
/// 5,000 random engines, loads, stops, coils and dead volumes: at most about 1.2e-6).
pub const ENERGY_BALANCE_REL: f64 = 1e-5;

/// Modes whose growth rates differ by less than this fraction (of the dominant one, or of 1 1/s)
/// are the same mode: the start-up waits out only the others.
pub const MODE_GAP_REL: f64 = 1e-9;

/// A short integration to a cycle's end must stop within this fraction of its step of the time
/// asked (else the end is interpolated).
pub const CYCLE_END_REL: f64 = 1e-9;

/// … and that step is taken as at least this fraction of the cycle end's time (a step of nearly
/// zero would make any stop a miss).
pub const CYCLE_END_STEP_FLOOR_REL: f64 = 1e-6;

/// A cycle's turning points (velocity zero) are located by this many secant steps, each an exact
/// state integrated from the sample before: the stroke to far below the limit-cycle tolerance.
pub const TURNING_POINT_ITER: usize = 4;

/// The regenerator's log-mean temperature term takes its limit 1/T_k when (T_h − T_k)/T_k is
/// below this.
pub const LOG_MEAN_LIMIT_BELOW: f64 = 1e-12;

/// A gas space that a trial step closes is held at this fraction of its equilibrium volume, so
/// the step stays finite and the run can report it.
pub const CLOSED_VOLUME_FLOOR: f64 = 1e-6;

/// Step of the central differences that linearize the nonlinear model, in scaled units.
pub const JACOBIAN_STEP: f64 = 1e-6;

/// An oscillation smaller than this fraction of the stop counts as died out.
pub const STALLED_AMPLITUDE_REL: f64 = 1e-6;

/// Fitting: relative step of the central differences behind the Jacobian (in log-parameter).
pub const FIT_DIFF_STEP: f64 = 1e-6;

/// Fitting: a singular value of the scaled Jacobian below this fraction of the largest means the
/// targets cannot identify that combination of unknowns.
pub const FIT_RANK_REL: f64 = 1e-6;

/// Fitting: a target counts as met when its residual is below this fraction of its value (or of
/// one unit for margins in dB and degrees).
pub const FIT_RESIDUAL_REL: f64 = 1e-6;

/// Fitting: weight of the pull toward the starting values (per unit of ln(parameter)), so that
/// where the targets leave a direction free the fit stays at the nearest solution instead of
/// drifting along it; small enough not to move an identifiable fit beyond `FIT_RESIDUAL_REL`.
pub const FIT_PRIOR_WEIGHT: f64 = 1e-6;

/// Sensitivities: a root λ of the characteristic polynomial is simple (dλ/dp = −c_p(λ)/c′(λ)
/// holds) when |c′(λ)| exceeds this fraction of Σ k·|c_k|·|λ|^(k−1); else its derivative is
/// reported undefined (a double pole).
pub const SIMPLE_ROOT_REL: f64 = 1e-9;

/// Sensitivities: a critical value's crossing is transversal (dv/dp = −C_p/C_v holds) when
/// |∂C/∂ln v| exceeds this fraction of the size of C's terms; else it is reported undefined.
pub const TRANSVERSAL_REL: f64 = 1e-12;

/// Monte Carlo: a sample's onset is first sought as a sign change of Δ3 in a bracket of this
/// relative half-width around the nominal onset, doubled until found (else the full search).
pub const MC_ONSET_BRACKET_REL: f64 = 0.02;

/// Monte Carlo: the onset found in the bracket is accepted when the engine's running state
/// differs at this relative distance below and above it.
pub const MC_ONSET_CONFIRM_REL: f64 = 1e-7;

/// Fitting: a fitted parameter (or a predicted figure) is unbounded when more than this fraction
/// of its direction (squared) lies in the directions the targets do not see (the eigenvectors of
/// JᵀWJ below `FIT_RANK_REL`² of the largest eigenvalue).
pub const FIT_UNBOUNDED_COMPONENT: f64 = 1e-6;

/// Harmonic balance: points of the quadrature over one period of the assumed harmonic motion
/// (trapezoidal, spectrally accurate where the forces are smooth, second order at a stop's kink).
pub const HB_QUADRATURE: usize = 512;

/// Harmonic balance: Newton stops when every residual (forces over the largest spring or inertia
/// force at the stop's width) is below this.
pub const HB_RESIDUAL_REL: f64 = 1e-10;

/// Harmonic balance: Newton iterations per solve at most.
pub const HB_NEWTON_MAX_ITER: usize = 40;

/// Harmonic balance: step of the central differences behind Newton's Jacobian, in scaled units.
pub const HB_DIFF_STEP: f64 = 1e-7;

/// Harmonic balance: the continuation in amplitude starts at this fraction of the piston's stop
/// (where the motion is linear to about its square) …
pub const HB_START_AMPLITUDE_REL: f64 = 1e-3;

/// … and steps by this many decades of amplitude (halved where Newton does not converge).
pub const HB_STEP_DECADES: f64 = 0.05;

/// Harmonic balance: a continuation step is taken only if the feedback gain moves by at most this
/// (else the step is halved): the describing curve stays resolved where the stops engage.
pub const HB_GAIN_STEP: f64 = 0.05;

/// Harmonic balance: Gauss–Legendre nodes on each stop's contact arc (the force there is smooth).
pub const HB_CONTACT_NODES: usize = 48;

/// Harmonic balance: Newton solves allowed in one prediction (b10b needs about 80); past it the
/// answer is a named 422, so no engine makes the continuation crawl for long.
pub const HB_MAX_SOLVES: usize = 2000;

/// Fourier series: a zero of a series is refined until Newton's step (or its bracket) is below
/// this, radians of the period's angle (a few units in the last place of 2π).
pub const FOURIER_ZERO_ANGLE: f64 = 1e-14;

/// Fourier series: Newton/bisection steps refining one zero at most (bisection alone halves a
/// grid step of 2π/64 below `FOURIER_ZERO_ANGLE` in 40).
pub const FOURIER_ZERO_MAX_ITER: usize = 60;

/// Multi-harmonic balance: angles of the time grid per harmonic balanced (the pressure and the
/// gas's work are sampled there; the stops are integrated on their contact arcs instead) …
pub const HB_AFT_SAMPLES_PER_HARMONIC: usize = 8;

/// … and at least this many.
pub const HB_AFT_MIN_SAMPLES: usize = 128;

/// Multi-harmonic balance: step of the forward differences behind Newton's Jacobian, in scaled
/// units (about the square root of the residual's rounding).
pub const HB_AFT_DIFF_STEP: f64 = 1e-8;

/// Multi-harmonic balance: Newton iterations per solve at most.
pub const HB_AFT_MAX_ITER: usize = 40;

/// Harmonic balance: halvings of a Newton step tried before giving up on its direction.
pub const HB_LINE_SEARCH_HALVINGS: usize = 30;

/// Multi-harmonic balance: the first stage of harmonics solved from the first-harmonic solution
/// (then doubled up to the number asked for; 3 carries the contact's main odd harmonic).
pub const HB_AFT_FIRST_STAGE: usize = 3;

/// Multi-harmonic balance: where Newton cannot add a stage's harmonics at once, their nonlinear
/// forces are brought in by a homotopy in steps of at most this fraction …
pub const HB_AFT_BLEND_STEP: f64 = 0.25;

/// … halved where Newton fails, down to this (then the stage, and the prediction, fail).
pub const HB_AFT_BLEND_MIN_STEP: f64 = 1.0 / 256.0;

/// Multi-harmonic balance: Newton solves allowed over its stages and homotopies (b10b needs 7);
/// past it the prediction reports no limit cycle found, so no engine makes it crawl for long.
pub const HB_AFT_MAX_SOLVES: usize = 200;

/// Newton's iteration for a Gauss–Legendre node on [−1, 1] stops when its step is below this.
pub const GAUSS_NODE_ABS: f64 = 1e-15;

/// Relative step in a load field for the growth's slope dσ/d ln(field) that stroke control's
/// gains are proposed from (central difference).
pub const CONTROL_SLOPE_STEP_REL: f64 = 1e-4;

/// A controlled run holds its stroke when its last cycle is within this of the set point…
pub const SETTLED_REL: f64 = 0.02;

/// …and its cycles vary by at most this (of the set point) over the last `STEADY_WINDOW_S`.
pub const STEADY_REL: f64 = 0.01;

/// The window over which a controlled stroke's variation is measured, s.
pub const STEADY_WINDOW_S: f64 = 1.0;

/// Relative step in ln(field) of the central differences of the loaded machine's sensitivities
/// (truncation ~1e-12, rounding ~1e-10 of the derivative).
pub const LOADED_SENSITIVITY_STEP_REL: f64 = 1e-6;

/// Design to requirements (`analysis::design`): the solver aims this fraction of each bound's
/// scale inside it, so that a design it returns meets the bound outright.
pub const DESIGN_INSIDE_REL: f64 = 1e-4;
/// A met requirement binds (limits the optimum) when its slack is within this fraction of its
/// bound's scale.
pub const DESIGN_BINDING_REL: f64 = 1e-3;
/// A requirement whose figure the machine does not have counts as missed by this much (in units
/// of its bound's scale), and an objective it does not have costs this.
pub const DESIGN_MISSING_MARGIN: f64 = 1.0;
pub const DESIGN_MISSING_COST: f64 = 1e3;
/// The solver's first step and its last, in the variables' normalised coordinates (each range
/// is 0 to 1), and its evaluations per variable and start.
pub const DESIGN_RHO_BEGIN: f64 = 0.1;
pub const DESIGN_X_TOL: f64 = 1e-4;
pub const DESIGN_EVALS_PER_VARIABLE: usize = 60;
/// Two designs are one when no normalised coordinate differs by more than this.
pub const DESIGN_DISTINCT: f64 = 1e-3;
/// Designs returned at most.
pub const DESIGN_CANDIDATES: usize = 10;
/// A Pareto front's level after the first two starts from the last level's design and this many
/// of the seeded points.
pub const DESIGN_FRONT_STARTS: usize = 1;
/// Where no design meets every requirement: each requirement, and each pair, is searched alone
/// from this many of the seeded starts to say which cannot be met and which conflict.
pub const DESIGN_DIAGNOSE_STARTS: usize = 4;
/// "Start it here": the growth rate a change must reach when none is asked, 1/s; the starts of
/// each one- or two-field search; the changes of each kind returned.
pub const START_HERE_MARGIN_PER_S: f64 = 0.5;
pub const START_HERE_STARTS: usize = 3;
pub const START_HERE_RANKED: usize = 5;
