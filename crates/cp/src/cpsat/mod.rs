//! OR-Tools CP-SAT 9.15 through its C API, loaded at run time.
//!
//! The library is `libortools.so.9` from the PyPI wheel `ortools==9.15.6755`, unpacked by
//! `scripts/fetch-ortools` into `third_party/ortools/` (the wheel's `ortools/.libs/` and
//! `ortools.libs/` side by side, so the library finds its own dependencies). The environment
//! variable [`LIB_ENV`] names another path (the library file, or a folder holding it).
//!
//! Models cross the C boundary as serialized `CpModelProto`/`SatParameters` messages whose Rust
//! types are generated from the exact 9.15 schema (checked in, no protoc needed). CP-SAT aborts
//! the process on malformed bytes, so only messages built here from a validated [`Model`] are
//! sent. The C API has no solution callback: intermediate solutions come from CP-SAT's solution
//! pool (`solution_pool_size`, `fill_additional_solutions_in_response`).

use std::ffi::{c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use prost::Message;

use crate::{
    Backend, Capabilities, Constraint, CpError, LinearExpr, Lit, Model, SolveParams, SolveResult,
    Status, VarSelection,
};

#[allow(missing_docs, clippy::all)]
mod proto {
    include!("operations_research.sat.rs");
}

/// Environment variable overriding where `libortools.so.9` is loaded from.
pub const LIB_ENV: &str = "PREFSCHED_ORTOOLS_LIB";
/// The OR-Tools version whose schema and library this backend is built for.
pub const VERSION: &str = "9.15.6755";
const LIB_NAME: &str = "libortools.so.9";
const FIX: &str = "run scripts/fetch-ortools (downloads the pinned ortools wheel with pip), \
                   or set PREFSCHED_ORTOOLS_LIB to the path of libortools.so.9";

type SolveFn = unsafe extern "C" fn(
    env: *mut c_void,
    model: *const c_void,
    model_len: c_int,
    params: *const c_void,
    params_len: c_int,
    response: *mut *mut c_void,
    response_len: *mut c_int,
);
type NewEnvFn = unsafe extern "C" fn() -> *mut c_void;
type EnvFn = unsafe extern "C" fn(env: *mut c_void);

extern "C" {
    fn free(ptr: *mut c_void);
}

struct Lib {
    _lib: libloading::Library,
    solve: SolveFn,
    new_env: NewEnvFn,
    destroy_env: EnvFn,
    stop: EnvFn,
    path: PathBuf,
}

/// The CP-SAT backend: a handle on the loaded library (cheap to clone).
#[derive(Clone)]
pub struct CpSat {
    lib: Arc<Lib>,
}

impl std::fmt::Debug for CpSat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CpSat({})", self.lib.path.display())
    }
}

/// Where the library is looked for, in order.
pub fn candidate_paths() -> Vec<PathBuf> {
    let rel = Path::new("third_party/ortools/ortools/.libs").join(LIB_NAME);
    let mut out = Vec::new();
    if let Some(p) = std::env::var_os(LIB_ENV) {
        let p = PathBuf::from(p);
        if p.is_dir() {
            out.push(p.join(LIB_NAME));
            out.push(p.join("ortools/.libs").join(LIB_NAME));
        } else {
            out.push(p);
        }
        return out;
    }
    let mut roots: Vec<PathBuf> = Vec::new();
    if let Ok(exe) = std::env::current_exe() {
        roots.extend(exe.ancestors().skip(1).map(Path::to_path_buf));
    }
    if let Ok(cwd) = std::env::current_dir() {
        roots.extend(cwd.ancestors().map(Path::to_path_buf));
    }
    roots.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."));
    for r in roots {
        let p = r.join(&rel);
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

impl CpSat {
    /// Load the library once per process (later calls reuse it, or repeat the first error).
    pub fn load() -> Result<CpSat, CpError> {
        static LIB: OnceLock<Result<Arc<Lib>, String>> = OnceLock::new();
        LIB.get_or_init(|| load_lib().map(Arc::new))
            .clone()
            .map(|lib| CpSat { lib })
            .map_err(CpError::Library)
    }

    /// The file the library was loaded from.
    pub fn library_path(&self) -> &Path {
        &self.lib.path
    }
}

fn load_lib() -> Result<Lib, String> {
    let candidates = candidate_paths();
    let Some(path) = candidates.iter().find(|p| p.is_file()) else {
        let looked: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
        return Err(format!(
            "CP-SAT library {LIB_NAME} not found (looked in: {}); to fix: {FIX}",
            looked.join(", ")
        ));
    };
    // SAFETY: loading runs the library's initialisers; libortools is a plain C++ library whose
    // initialisers only register flags and protobuf descriptors.
    let lib = unsafe { libloading::Library::new(path) }.map_err(|e| {
        format!(
            "CP-SAT library {} failed to load: {e}; to fix: {FIX}",
            path.display()
        )
    })?;
    let sym_err = |e: libloading::Error| {
        format!(
            "CP-SAT library {} lacks the C API ({e}); it must be OR-Tools {VERSION}; to fix: {FIX}",
            path.display()
        )
    };
    // SAFETY: the symbol types match ortools/sat/c_api/cp_solver_c.h of OR-Tools 9.15.
    unsafe {
        let solve = *lib
            .get::<SolveFn>(b"SolveCpInterruptible\0")
            .map_err(sym_err)?;
        let new_env = *lib.get::<NewEnvFn>(b"SolveCpNewEnv\0").map_err(sym_err)?;
        let destroy_env = *lib.get::<EnvFn>(b"SolveCpDestroyEnv\0").map_err(sym_err)?;
        let stop = *lib.get::<EnvFn>(b"SolveCpStopSearch\0").map_err(sym_err)?;
        Ok(Lib {
            _lib: lib,
            solve,
            new_env,
            destroy_env,
            stop,
            path: path.clone(),
        })
    }
}

/// A solve environment; destroyed on drop.
struct Env<'a> {
    lib: &'a Lib,
    ptr: *mut c_void,
}

// SAFETY: the environment is a heap object whose StopSearch is documented to be callable from
// another thread while SolveCpInterruptible runs.
unsafe impl Send for Env<'_> {}
unsafe impl Sync for Env<'_> {}

impl Drop for Env<'_> {
    fn drop(&mut self) {
        // SAFETY: ptr came from SolveCpNewEnv and is destroyed once, after the solve returned.
        unsafe { (self.lib.destroy_env)(self.ptr) }
    }
}

fn lin(expr: &LinearExpr) -> proto::LinearExpressionProto {
    let e = expr.normalized();
    proto::LinearExpressionProto {
        vars: e.terms.iter().map(|&(_, v)| v.0 as i32).collect(),
        coeffs: e.terms.iter().map(|&(c, _)| c).collect(),
        offset: e.offset,
    }
}

fn lit(l: Lit) -> i32 {
    let i = l.var.0 as i32;
    if l.negated {
        -i - 1
    } else {
        i
    }
}

fn constraint(c: proto::constraint_proto::Constraint, enforce: Vec<i32>) -> proto::ConstraintProto {
    proto::ConstraintProto {
        name: String::new(),
        enforcement_literal: enforce,
        constraint: Some(c),
    }
}

/// Translate a validated model into CP-SAT's message.
fn to_proto(model: &Model) -> proto::CpModelProto {
    use proto::constraint_proto::Constraint as C;
    let mut out = proto::CpModelProto {
        variables: model
            .vars()
            .iter()
            .map(|v| proto::IntegerVariableProto {
                name: v.name.clone(),
                domain: vec![v.lb, v.ub],
            })
            .collect(),
        ..Default::default()
    };
    let mut cons = Vec::new();
    for c in model.constraints() {
        match c {
            Constraint::Linear {
                expr,
                lb,
                ub,
                enforce,
            } => {
                let e = expr.normalized();
                let sh = |b: i64| {
                    if b == i64::MIN || b == i64::MAX {
                        b
                    } else {
                        b - e.offset
                    }
                };
                cons.push(constraint(
                    C::Linear(proto::LinearConstraintProto {
                        vars: e.terms.iter().map(|&(_, v)| v.0 as i32).collect(),
                        coeffs: e.terms.iter().map(|&(c, _)| c).collect(),
                        domain: vec![sh(*lb), sh(*ub)],
                    }),
                    enforce.iter().copied().map(lit).collect(),
                ));
            }
            Constraint::BoolOr(lits) => cons.push(constraint(
                C::BoolOr(proto::BoolArgumentProto {
                    literals: lits.iter().copied().map(lit).collect(),
                }),
                vec![],
            )),
            Constraint::Max { target, exprs } => cons.push(constraint(
                C::LinMax(proto::LinearArgumentProto {
                    target: Some(lin(&LinearExpr::from(*target))),
                    exprs: exprs.iter().map(lin).collect(),
                }),
                vec![],
            )),
            Constraint::Min { target, exprs } => cons.push(constraint(
                C::LinMax(proto::LinearArgumentProto {
                    target: Some(lin(&-LinearExpr::from(*target))),
                    exprs: exprs.iter().map(|e| lin(&-e.clone())).collect(),
                }),
                vec![],
            )),
            Constraint::Abs { target, expr } => cons.push(constraint(
                C::LinMax(proto::LinearArgumentProto {
                    target: Some(lin(&LinearExpr::from(*target))),
                    exprs: vec![lin(expr), lin(&-expr.clone())],
                }),
                vec![],
            )),
            Constraint::NoOverlap(intervals) => {
                let mut ids = Vec::with_capacity(intervals.len());
                // Zero-size intervals are left out: empty, they overlap nothing (see
                // `Interval`), while CP-SAT would keep them out of other intervals' interiors.
                for iv in intervals.iter().filter(|iv| iv.size > 0) {
                    ids.push(cons.len() as i32);
                    cons.push(constraint(
                        C::Interval(proto::IntervalConstraintProto {
                            start: Some(lin(&iv.start.into())),
                            end: Some(lin(&(LinearExpr::from(iv.start) + iv.size))),
                            size: Some(lin(&iv.size.into())),
                        }),
                        vec![],
                    ));
                }
                cons.push(constraint(
                    C::NoOverlap(proto::NoOverlapConstraintProto { intervals: ids }),
                    vec![],
                ));
            }
        }
    }
    out.constraints = cons;
    if let Some(obj) = model.objective() {
        let e = obj.normalized();
        out.objective = Some(proto::CpObjectiveProto {
            vars: e.terms.iter().map(|&(_, v)| v.0 as i32).collect(),
            coeffs: e.terms.iter().map(|&(c, _)| c).collect(),
            offset: e.offset as f64,
            scaling_factor: 1.0,
            ..Default::default()
        });
    }
    if !model.hints().is_empty() {
        out.solution_hint = Some(proto::PartialVariableAssignment {
            vars: model.hints().iter().map(|&(v, _)| v.0 as i32).collect(),
            values: model.hints().iter().map(|&(_, x)| x).collect(),
        });
    }
    if let Some(s) = model.strategy() {
        use proto::decision_strategy_proto::{DomainReductionStrategy, VariableSelectionStrategy};
        out.search_strategy = vec![proto::DecisionStrategyProto {
            variables: s.vars.iter().map(|v| v.0 as i32).collect(),
            exprs: vec![],
            variable_selection_strategy: match s.selection {
                VarSelection::LowestMin => VariableSelectionStrategy::ChooseLowestMin as i32,
                VarSelection::InOrder => VariableSelectionStrategy::ChooseFirst as i32,
            },
            domain_reduction_strategy: DomainReductionStrategy::SelectMinValue as i32,
        }];
    }
    out
}

fn to_params(params: &SolveParams) -> proto::SatParameters {
    proto::SatParameters {
        max_time_in_seconds: params.time_limit.map(|d| d.as_secs_f64()),
        max_deterministic_time: params.deterministic_limit,
        num_workers: Some(params.workers.max(1) as i32),
        random_seed: Some((params.seed % (i32::MAX as u64)) as i32),
        log_search_progress: Some(params.log),
        solution_pool_size: (params.pool_size > 0).then(|| (params.pool_size + 1) as i32),
        fill_additional_solutions_in_response: (params.pool_size > 0).then_some(true),
        ..Default::default()
    }
}

/// The serialized model and parameters exactly as sent to the library (for tests and tools).
pub fn encode(model: &Model, params: &SolveParams) -> Result<(Vec<u8>, Vec<u8>), CpError> {
    model.validate()?;
    Ok((
        to_proto(model).encode_to_vec(),
        to_params(params).encode_to_vec(),
    ))
}

impl Backend for CpSat {
    fn name(&self) -> &'static str {
        "cpsat"
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            parallel: true,
            best_bound: true,
            deterministic_limit: true,
        }
    }

    fn solve(&self, model: &Model, params: &SolveParams) -> Result<SolveResult, CpError> {
        let (model_bytes, param_bytes) = encode(model, params)?;
        let len = |b: &[u8]| {
            c_int::try_from(b.len())
                .map_err(|_| CpError::InvalidModel("model larger than 2 GiB".into()))
        };
        let (model_len, param_len) = (len(&model_bytes)?, len(&param_bytes)?);
        let lib = &*self.lib;
        let started = Instant::now();
        // SAFETY: SolveCpNewEnv returns a fresh environment owned by `env`.
        let env = Env {
            lib,
            ptr: unsafe { (lib.new_env)() },
        };
        let mut out_ptr: *mut c_void = std::ptr::null_mut();
        let mut out_len: c_int = 0;
        let done = std::sync::atomic::AtomicBool::new(false);
        let stopped = std::thread::scope(|scope| {
            let watcher = params.stop.as_ref().map(|token| {
                let (env, done) = (&env, &done);
                scope.spawn(move || {
                    while !done.load(std::sync::atomic::Ordering::SeqCst) {
                        if token.is_stopped() {
                            // SAFETY: the environment lives until the scope ends.
                            unsafe { (lib.stop)(env.ptr) };
                            return true;
                        }
                        std::thread::sleep(Duration::from_millis(5));
                    }
                    false
                })
            });
            // SAFETY: buffers are valid for the given lengths; the response is allocated by
            // the library with malloc and freed below.
            unsafe {
                (lib.solve)(
                    env.ptr,
                    model_bytes.as_ptr().cast(),
                    model_len,
                    param_bytes.as_ptr().cast(),
                    param_len,
                    &mut out_ptr,
                    &mut out_len,
                );
            }
            done.store(true, std::sync::atomic::Ordering::SeqCst);
            watcher.is_some_and(|w| w.join().unwrap_or(false))
        });
        let seconds = started.elapsed().as_secs_f64();
        if out_ptr.is_null() {
            return Err(CpError::Library("CP-SAT returned no response".into()));
        }
        // SAFETY: the library wrote out_len bytes at out_ptr.
        let bytes =
            unsafe { std::slice::from_raw_parts(out_ptr as *const u8, out_len.max(0) as usize) }
                .to_vec();
        // SAFETY: allocated with malloc by the library; freed once.
        unsafe { free(out_ptr) };
        drop(env);
        let resp = proto::CpSolverResponse::decode(bytes.as_slice())
            .map_err(|e| CpError::Library(format!("CP-SAT response did not decode: {e}")))?;
        let reported = resp.objective_value;
        let result = from_response(model, resp, seconds, stopped);
        model.verify("cpsat", &result)?;
        // CP-SAT's own objective value must be the model's objective on its solution.
        if let Some(o) = result.objective {
            if (reported - o as f64).abs() > 0.5 {
                return Err(CpError::WrongSolution {
                    backend: "cpsat",
                    detail: format!(
                        "CP-SAT reports objective {reported}, its solution evaluates to {o}"
                    ),
                });
            }
        }
        Ok(result)
    }
}

fn from_response(
    model: &Model,
    resp: proto::CpSolverResponse,
    seconds: f64,
    stopped: bool,
) -> SolveResult {
    use proto::CpSolverStatus as S;
    let status = match S::try_from(resp.status).unwrap_or(S::Unknown) {
        S::Optimal => Status::Optimal,
        S::Feasible => Status::Feasible,
        S::Infeasible => Status::Infeasible,
        S::ModelInvalid => Status::ModelInvalid,
        S::Unknown => Status::Unknown,
    };
    let mut result = SolveResult::empty(status, seconds);
    result.deterministic_time = Some(resp.deterministic_time);
    result.stopped = stopped;
    if status.has_solution() && resp.solution.len() != model.vars().len() {
        // Never hand on a status that promises a solution without one.
        result.status = Status::Unknown;
    } else if status.has_solution() {
        let obj = model.objective();
        result.objective = obj.map(|o| crate::eval(o, &resp.solution));
        if obj.is_some() {
            result.bound = Some(resp.best_objective_bound.ceil() as i64);
        }
        for s in resp.additional_solutions {
            if s.values.len() == resp.solution.len() && s.values != resp.solution {
                result.pool.push(s.values);
            }
        }
        // Best last: the pool is sorted by objective, best first.
        result.pool.reverse();
        result.values = resp.solution;
    } else if status == Status::Infeasible {
        result.bound = None;
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_use_cpsat_negation_encoding() {
        let mut m = Model::new();
        let _x = m.new_int(0, 5, "x");
        let b = m.new_bool("b");
        assert_eq!(lit(b.into()), 1);
        assert_eq!(lit(!b), -2);
    }
}
