//! Pumpkin 0.5 (pure Rust, lazy clause generation), always built in.
//!
//! Pumpkin works with `i32` values: every domain, coefficient and the range of every linear
//! expression must fit, or the solve fails with [`CpError::Overflow`] before anything is posted.
//! Pumpkin runs on one thread and reports no bound for unfinished optimisations.
//!
//! Search: hints become a warm-start brancher; the model's [`crate::DecisionStrategy`] comes
//! next (for makespan models a start-time brancher — smallest lower bound first, minimum value —
//! proves optima far faster than Pumpkin's default search); Pumpkin's default brancher covers
//! the remaining variables.
//!
//! Pumpkin has no deterministic time. [`SolveParams::deterministic_limit`] `d` is mapped to
//! `d × STEPS_PER_DETERMINISTIC_UNIT` search steps (calls of the solver's termination check,
//! one per search loop iteration), which is reproducible for a seed on any machine.

use std::ops::ControlFlow;
use std::time::Instant;

use pumpkin_conflict_resolvers::resolvers::ResolutionResolver;
use pumpkin_core::branching::branchers::dynamic_brancher::DynamicBrancher;
use pumpkin_core::branching::branchers::independent_variable_value_brancher::IndependentVariableValueBrancher;
use pumpkin_core::branching::branchers::warm_start::WarmStart;
use pumpkin_core::branching::value_selection::InDomainMin;
use pumpkin_core::branching::variable_selection::{InputOrder, Smallest};
use pumpkin_core::branching::Brancher;
use pumpkin_core::optimisation::linear_sat_unsat::LinearSatUnsat;
use pumpkin_core::optimisation::OptimisationDirection;
use pumpkin_core::options::SolverOptions;
use pumpkin_core::proof::ConstraintTag;
use pumpkin_core::rand::rngs::SmallRng;
use pumpkin_core::rand::SeedableRng;
use pumpkin_core::results::{
    OptimisationResult, ProblemSolution, SatisfactionResult, SolutionReference,
};
use pumpkin_core::termination::TerminationCondition;
use pumpkin_core::variables::{AffineView, DomainId, Literal, TransformableVariable};
use pumpkin_core::Solver;
use pumpkin_propagators::disjunctive::ArgDisjunctiveTask;

use crate::{
    Backend, Capabilities, Constraint, CpError, LinearExpr, Lit, Model, SolveParams, SolveResult,
    Status, StopToken, VarSelection,
};

/// Search steps per unit of [`SolveParams::deterministic_limit`].
pub const STEPS_PER_DETERMINISTIC_UNIT: f64 = 50_000.0;
const NAME: &str = "pumpkin";

/// The Pumpkin backend.
#[derive(Clone, Copy, Debug, Default)]
pub struct Pumpkin;

impl Backend for Pumpkin {
    fn name(&self) -> &'static str {
        NAME
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            parallel: false,
            best_bound: false,
            deterministic_limit: false,
        }
    }

    fn solve(&self, model: &Model, params: &SolveParams) -> Result<SolveResult, CpError> {
        let mut r = self.run(model, params)?;
        r.solver = "pumpkin";
        Ok(r)
    }
}

impl Pumpkin {
    fn run(&self, model: &Model, params: &SolveParams) -> Result<SolveResult, CpError> {
        // No assumption interface here: they are constraints, and no core comes back.
        let fixed;
        let model = if model.assumptions().is_empty() {
            model
        } else {
            fixed = model.assumptions_fixed();
            &fixed
        };
        model.validate()?;
        check_range(model)?;
        let started = Instant::now();
        let mut built = Built::new(model, params.seed);
        built.post_all(model);
        let mut termination = Termination {
            deadline: params.time_limit.map(|d| started + d),
            steps_left: params
                .deterministic_limit
                .map(|d| (d.max(0.0) * STEPS_PER_DETERMINISTIC_UNIT) as u64),
            stop: params.stop.clone(),
            stopped: false,
        };
        let mut brancher = built.brancher(model);
        let mut resolver = ResolutionResolver::default();
        let n = model.vars().len();
        let doms = built.doms.clone();
        let extract = |s: &SolutionReference| -> Vec<i64> {
            doms[..n]
                .iter()
                .map(|&d| s.get_integer_value(d) as i64)
                .collect()
        };

        let mut result = match built.objective {
            None => match built
                .solver
                .satisfy(&mut brancher, &mut termination, &mut resolver)
            {
                SatisfactionResult::Satisfiable(s) => {
                    let mut r = SolveResult::empty(Status::Optimal, 0.0);
                    r.values = extract(&s.solution());
                    r
                }
                SatisfactionResult::Unsatisfiable(..) => {
                    SolveResult::empty(Status::Infeasible, 0.0)
                }
                SatisfactionResult::Unknown(..) => SolveResult::empty(Status::Unknown, 0.0),
            },
            Some(obj) => {
                let mut seen: Vec<Vec<i64>> = Vec::new();
                let keep = params.pool_size;
                let callback = |_: &Solver,
                                s: SolutionReference,
                                _: &DynamicBrancher,
                                _: &ResolutionResolver|
                 -> ControlFlow<()> {
                    seen.push(extract(&s));
                    if seen.len() > keep + 1 {
                        seen.remove(0);
                    }
                    ControlFlow::Continue(())
                };
                let outcome = built.solver.optimise(
                    &mut brancher,
                    &mut termination,
                    &mut resolver,
                    LinearSatUnsat::new(OptimisationDirection::Minimise, obj, callback),
                );
                let (status, solution) = match outcome {
                    OptimisationResult::Optimal(s) => (Status::Optimal, Some(s)),
                    OptimisationResult::Satisfiable(s) => (Status::Feasible, Some(s)),
                    OptimisationResult::Stopped(s, ()) => (Status::Feasible, Some(s)),
                    OptimisationResult::Unsatisfiable => (Status::Infeasible, None),
                    OptimisationResult::Unknown => (Status::Unknown, None),
                };
                let mut r = SolveResult::empty(status, 0.0);
                if let Some(s) = solution {
                    r.values = extract(&s.as_reference());
                    seen.retain(|v| *v != r.values);
                    let extra = seen.len().saturating_sub(keep);
                    r.pool = seen.split_off(extra);
                }
                r
            }
        };
        model.verify(NAME, &result)?;
        if result.status.has_solution() {
            result.objective = model.objective().map(|o| crate::eval(o, &result.values));
            if result.status == Status::Optimal {
                result.bound = result.objective;
            }
        }
        result.stopped = termination.stopped;
        result.seconds = started.elapsed().as_secs_f64();
        Ok(result)
    }
}

/// Fails with [`CpError::Overflow`] when a value of the model does not fit in `i32`.
fn check_range(model: &Model) -> Result<(), CpError> {
    let fits = |x: i64| i32::try_from(x).is_ok();
    let overflow = |what: String| {
        Err(CpError::Overflow {
            backend: NAME,
            what,
        })
    };
    for v in model.vars() {
        if !fits(v.lb) || !fits(v.ub) {
            return overflow(format!(
                "the domain [{}, {}] of variable {}",
                v.lb, v.ub, v.name
            ));
        }
    }
    let check_expr = |e: &LinearExpr, what: &str| -> Result<(), CpError> {
        let (lo, hi) = model.expr_bounds(e);
        if e.terms.iter().any(|&(c, _)| !fits(c)) || !fits(lo) || !fits(hi) {
            return overflow(format!("the range [{lo}, {hi}] of {what}"));
        }
        Ok(())
    };
    let check_bound = |b: i64, e: &LinearExpr| -> Result<(), CpError> {
        if b != i64::MIN && b != i64::MAX && !fits(b.saturating_sub(e.offset)) {
            return overflow(format!("the bound {b} of a linear constraint"));
        }
        Ok(())
    };
    for c in model.constraints() {
        match c {
            Constraint::Linear { expr, lb, ub, .. } => {
                check_expr(expr, "a linear constraint")?;
                check_bound(*lb, expr)?;
                check_bound(*ub, expr)?;
            }
            Constraint::Max { exprs, .. } | Constraint::Min { exprs, .. } => {
                for e in exprs {
                    check_expr(e, "an argument of max/min")?;
                }
            }
            Constraint::Abs { expr, .. } => check_expr(expr, "the argument of abs")?,
            Constraint::NoOverlap(ivs) => {
                for iv in ivs {
                    let end = model.vars()[iv.start.index()].ub.saturating_add(iv.size);
                    if !fits(iv.size) || !fits(end) {
                        return overflow(format!(
                            "an interval of size {} ending at {end}",
                            iv.size
                        ));
                    }
                }
            }
            Constraint::BoolOr(_) => {}
        }
    }
    if let Some(o) = model.objective() {
        check_expr(o, "the objective")?;
    }
    Ok(())
}

/// Stops the search at a deadline, after a number of steps, or when a token is set.
struct Termination {
    deadline: Option<Instant>,
    steps_left: Option<u64>,
    stop: Option<StopToken>,
    stopped: bool,
}

impl TerminationCondition for Termination {
    fn should_stop(&mut self) -> bool {
        if let Some(steps) = &mut self.steps_left {
            if *steps == 0 {
                return true;
            }
            *steps -= 1;
        }
        if self.stop.as_ref().is_some_and(StopToken::is_stopped) {
            self.stopped = true;
            return true;
        }
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// The Pumpkin solver with the model posted.
struct Built {
    solver: Solver,
    /// One domain per model variable, then auxiliary variables.
    doms: Vec<DomainId>,
    tag: ConstraintTag,
    objective: Option<AffineView<DomainId>>,
}

type View = AffineView<DomainId>;

impl Built {
    fn new(model: &Model, seed: u64) -> Built {
        let mut solver = Solver::with_options(SolverOptions {
            random_generator: SmallRng::seed_from_u64(seed),
            ..SolverOptions::default()
        });
        let doms = model
            .vars()
            .iter()
            .map(|v| solver.new_bounded_integer(v.lb as i32, v.ub as i32))
            .collect();
        let tag = solver.new_constraint_tag();
        Built {
            solver,
            doms,
            tag,
            objective: None,
        }
    }

    fn lit(&self, l: Lit) -> Literal {
        let x = Literal::new(self.doms[l.var.as_int().index()]);
        if l.negated {
            !x
        } else {
            x
        }
    }

    fn terms(&self, e: &LinearExpr) -> Vec<View> {
        e.terms
            .iter()
            .map(|&(c, v)| self.doms[v.index()].scaled(c as i32))
            .collect()
    }

    /// A single view equal to `e`, through an auxiliary variable when it has several terms.
    fn view(&mut self, model: &Model, e: &LinearExpr) -> View {
        let e = e.normalized();
        match e.terms.as_slice() {
            [(c, v)] => self.doms[v.index()]
                .scaled(*c as i32)
                .offset(e.offset as i32),
            _ => {
                let (lo, hi) = model.expr_bounds(&e);
                let aux = self.solver.new_bounded_integer(lo as i32, hi as i32);
                self.doms.push(aux);
                let mut terms = self.terms(&e);
                terms.push(aux.scaled(-1));
                let c = pumpkin_constraints::equals(terms, -(e.offset as i32), self.tag);
                self.solver.add_constraint(c).post();
                aux.scaled(1)
            }
        }
    }

    /// A literal true iff all of `lits` hold.
    fn conjunction(&mut self, lits: &[Lit]) -> Literal {
        if let [l] = lits {
            return self.lit(*l);
        }
        let all = self.solver.new_literal();
        let lits: Vec<Literal> = lits.iter().map(|&l| self.lit(l)).collect();
        for &l in &lits {
            let c = pumpkin_constraints::clause(vec![!all, l], self.tag);
            self.solver.add_constraint(c).post();
        }
        let mut back: Vec<Literal> = lits.iter().map(|&l| !l).collect();
        back.push(all);
        let c = pumpkin_constraints::clause(back, self.tag);
        self.solver.add_constraint(c).post();
        all
    }

    fn post_linear(&mut self, expr: &LinearExpr, lb: i64, ub: i64, enforce: &[Lit]) {
        let e = expr.normalized();
        let enforce_lit = (!enforce.is_empty()).then(|| self.conjunction(enforce));
        if e.terms.is_empty() {
            if lb <= e.offset && e.offset <= ub {
                return;
            }
            // An unsatisfiable constant constraint: its enforcement must be false.
            let clause = match enforce_lit {
                Some(l) => vec![!l],
                None => vec![self.solver.get_false_literal()],
            };
            let c = pumpkin_constraints::clause(clause, self.tag);
            self.solver.add_constraint(c).post();
            return;
        }
        let off = e.offset;
        let terms = self.terms(&e);
        let tag = self.tag;
        macro_rules! post {
            ($c:expr) => {{
                let poster = self.solver.add_constraint($c);
                match enforce_lit {
                    Some(l) => poster.implied_by(l),
                    None => poster.post(),
                }
            }};
        }
        if lb == ub {
            post!(pumpkin_constraints::equals(terms, (lb - off) as i32, tag));
            return;
        }
        if ub != i64::MAX {
            post!(pumpkin_constraints::less_than_or_equals(
                terms.clone(),
                (ub - off) as i32,
                tag
            ));
        }
        if lb != i64::MIN {
            post!(pumpkin_constraints::greater_than_or_equals(
                terms,
                (lb - off) as i32,
                tag
            ));
        }
    }

    fn post_all(&mut self, model: &Model) {
        for c in model.constraints() {
            match c {
                Constraint::Linear {
                    expr,
                    lb,
                    ub,
                    enforce,
                } => self.post_linear(expr, *lb, *ub, enforce),
                Constraint::BoolOr(lits) => {
                    let lits: Vec<Literal> = lits.iter().map(|&l| self.lit(l)).collect();
                    let c = pumpkin_constraints::clause(lits, self.tag);
                    self.solver.add_constraint(c).post();
                }
                Constraint::Max { target, exprs } | Constraint::Min { target, exprs } => {
                    let views: Vec<View> = exprs.iter().map(|e| self.view(model, e)).collect();
                    let t = self.doms[target.index()];
                    if matches!(c, Constraint::Max { .. }) {
                        let c = pumpkin_constraints::maximum(views, t, self.tag);
                        self.solver.add_constraint(c).post();
                    } else {
                        let c = pumpkin_constraints::minimum(views, t, self.tag);
                        self.solver.add_constraint(c).post();
                    }
                }
                Constraint::Abs { target, expr } => {
                    let v = self.view(model, expr);
                    let c = pumpkin_constraints::absolute(v, self.doms[target.index()], self.tag);
                    self.solver.add_constraint(c).post();
                }
                Constraint::NoOverlap(ivs) => {
                    // Zero-size intervals are left out: empty, they overlap nothing (see
                    // `Interval`), while `disjunctive_strict` would keep them out of other
                    // tasks' interiors (MiniZinc's strict semantics).
                    let tasks: Vec<ArgDisjunctiveTask<DomainId>> = ivs
                        .iter()
                        .filter(|iv| iv.size > 0)
                        .map(|iv| ArgDisjunctiveTask {
                            start_time: self.doms[iv.start.index()],
                            processing_time: iv.size as i32,
                        })
                        .collect();
                    if tasks.len() > 1 {
                        let c = pumpkin_constraints::disjunctive_strict(tasks, self.tag);
                        self.solver.add_constraint(c).post();
                    }
                }
            }
        }
        if let Some(obj) = model.objective() {
            self.objective = Some(self.view(model, obj));
        }
    }

    fn brancher(&self, model: &Model) -> DynamicBrancher {
        let mut branchers: Vec<Box<dyn Brancher>> = Vec::new();
        if !model.hints().is_empty() {
            let vars: Vec<DomainId> = model
                .hints()
                .iter()
                .map(|&(v, _)| self.doms[v.index()])
                .collect();
            let vals: Vec<i32> = model
                .hints()
                .iter()
                .map(|&(v, x)| {
                    let info = &model.vars()[v.index()];
                    x.clamp(info.lb, info.ub) as i32
                })
                .collect();
            branchers.push(Box::new(WarmStart::new(&vars, &vals)));
        }
        if let Some(s) = model.strategy() {
            let vars: Vec<DomainId> = s.vars.iter().map(|v| self.doms[v.index()]).collect();
            if !vars.is_empty() {
                match s.selection {
                    VarSelection::LowestMin => branchers.push(Box::new(
                        IndependentVariableValueBrancher::new(Smallest::new(&vars), InDomainMin),
                    )),
                    VarSelection::InOrder => branchers.push(Box::new(
                        IndependentVariableValueBrancher::new(InputOrder::new(&vars), InDomainMin),
                    )),
                }
            }
        }
        branchers.push(Box::new(self.solver.default_brancher()));
        DynamicBrancher::new(branchers)
    }
}
