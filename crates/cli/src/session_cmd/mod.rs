//! `prefsched session`: the elicitation loop in a terminal. Reads commands and sentences from
//! standard input line by line (so a script can be piped in), shows each round's schedules as
//! numbered lines with makespan and per-preference costs and the best one as a text Gantt
//! chart, and keeps everything in a SQLite session database.

use std::io::{BufRead, IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Mutex;

use anyhow::{Context, Result};
use prefsched_cp::{backend_for, Backend, BackendChoice, Status, StopToken};
use prefsched_plan::{Limit, PlanError};
use prefsched_prefs::Translator;
use prefsched_render::{ColorKey, TextOptions};
use prefsched_session::{Pending, Round, Session, SessionError, SessionId, Settings, Store};

mod commands;
mod view;

use crate::prefs_cmd::TranslatorChoice;
use crate::{bad, describe, load, output, parse_backend, parse_seconds};
use commands::{read_line, Cmd, HELP};
use view::satisfaction_words;
pub(crate) use view::{progress, progress_bar};

/// How rounds run: the settings of a new session (or changes to a resumed one).
#[derive(clap::Args, Clone, Debug, Default)]
pub(crate) struct RoundArgs {
    /// Diverse rounds (Algorithm 1's k) per elicitation round [default: 10; demo: 5].
    #[arg(long)]
    pub(crate) k: Option<usize>,
    /// Deterministic time per diverse round, so that replays give the same plans (the seed
    /// solve gets 5×) [default: 1; demo: 0.05].
    #[arg(long, allow_negative_numbers = true, value_name = "D", value_parser = parse_seconds)]
    pub(crate) round_dtime: Option<f64>,
    /// Plans shown per round [default: 20].
    #[arg(long)]
    pub(crate) shown: Option<usize>,
    /// Makespan bound factor α: plans keep t ≤ ⌊α·t_opt⌋ [default: 1.2].
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) alpha: Option<f64>,
    /// Features of interest for choosing the plans shown, comma-separated [default: all].
    #[arg(long, value_delimiter = ',')]
    pub(crate) features: Vec<String>,
    /// Solver: auto (CP-SAT when its library loads, else Pumpkin), cpsat (OR-Tools CP-SAT),
    /// pumpkin (pure Rust) or portfolio [default: auto].
    #[arg(long, value_parser = parse_backend)]
    pub(crate) backend: Option<BackendChoice>,
    /// Random seed of the solver [default: 0].
    #[arg(long)]
    pub(crate) seed: Option<u64>,
    /// Latent directions aimed at per round after Algorithm 1, one short solve each (0: off,
    /// the paper's method) [default: 40].
    #[arg(long, value_name = "N")]
    pub(crate) aim: Option<usize>,
    /// Deterministic time of each aimed solve [default: 0.05].
    #[arg(long, allow_negative_numbers = true, value_name = "D", value_parser = parse_seconds)]
    pub(crate) aim_dtime: Option<f64>,
}

impl RoundArgs {
    /// `base` with the options given applied.
    pub(crate) fn apply(&self, mut s: Settings) -> Settings {
        if let Some(k) = self.k {
            s.k = k;
        }
        if let Some(d) = self.round_dtime {
            s.round_limit = Limit::Deterministic(d);
            s.seed_limit = Limit::Deterministic(5.0 * d);
        }
        if let Some(n) = self.shown {
            s.shown = n;
        }
        if let Some(a) = self.alpha {
            s.alpha = a;
        }
        if !self.features.is_empty() {
            s.features = self.features.clone();
        }
        if let Some(b) = self.backend {
            s.backend = b;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(n) = self.aim {
            s.aim = n;
        }
        if let Some(d) = self.aim_dtime {
            s.aim_limit = Limit::Deterministic(d);
        }
        s
    }

    fn any(&self) -> bool {
        self.k.is_some()
            || self.round_dtime.is_some()
            || self.shown.is_some()
            || self.alpha.is_some()
            || !self.features.is_empty()
            || self.backend.is_some()
            || self.aim.is_some()
            || self.aim_dtime.is_some()
            || self.seed.is_some()
    }
}

/// Arguments of `prefsched session`.
#[derive(clap::Args)]
pub(crate) struct SessionArgs {
    /// Instance JSON file (not with --resume).
    #[arg(required_unless_present_any = ["resume", "list", "replay"], conflicts_with_all = ["resume", "list", "replay"])]
    instance: Option<PathBuf>,
    /// Session database (SQLite; created when missing).
    #[arg(long, value_name = "FILE", default_value = "prefsched-sessions.db")]
    db: PathBuf,
    /// Continue the session with this id.
    #[arg(long, value_name = "ID")]
    resume: Option<String>,
    /// List the sessions of the database and exit.
    #[arg(long)]
    list: bool,
    /// Run every round of session ID again and check that the plans are the same (exit code
    /// 1 if not).
    #[arg(long, value_name = "ID", conflicts_with_all = ["resume", "list"])]
    replay: Option<String>,
    #[command(flatten)]
    round: RoundArgs,
    /// Who reads the sentences.
    #[arg(long, value_enum, default_value_t = TranslatorChoice::Offline)]
    translator: TranslatorChoice,
    /// Colour tasks by this feature in the charts (default: the first feature in name order).
    #[arg(long, value_name = "FEATURE")]
    color_by: Option<String>,
    /// Never use colours in the charts.
    #[arg(long)]
    no_color: bool,
}

/// A session error that is the user's doing (exit code 2), or another failure.
pub(crate) fn session_error(e: SessionError) -> anyhow::Error {
    if e.is_bad_input() {
        bad(e.to_string())
    } else {
        anyhow::Error::new(e)
    }
}

/// The round running now, for Ctrl-C (`None` at the prompt: Ctrl-C then quits; everything
/// is already saved).
static CURRENT: Mutex<Option<StopToken>> = Mutex::new(None);

fn install_ctrl_c() {
    let _ = ctrlc::set_handler(|| {
        let current = CURRENT.lock().ok().and_then(|g| g.clone());
        match current {
            Some(t) if !t.is_stopped() => {
                eprintln!("\ninterrupted: ending the round, keeping the plans found so far");
                t.stop();
            }
            _ => {
                eprintln!("\ninterrupted; the session is saved");
                std::process::exit(130)
            }
        }
    });
}

pub(crate) fn run(args: &SessionArgs) -> Result<ExitCode> {
    // Listing, resuming and replaying read a database: they never make one.
    let reads_only = args.list || args.resume.is_some() || args.replay.is_some();
    let existed = args.db.exists();
    if args.db.is_dir() {
        return Err(bad(format!(
            "--db {}: is a folder; give the path of a session database file (e.g. {}/sessions.db)",
            args.db.display(),
            args.db.display()
        )));
    }
    if reads_only && !existed {
        return Err(bad(format!(
            "{}: no such session database (start one with `prefsched session INSTANCE --db {}`)",
            args.db.display(),
            args.db.display()
        )));
    }
    if reads_only && std::fs::metadata(&args.db).is_ok_and(|m| m.is_file() && m.len() == 0) {
        return Err(bad(format!(
            "{}: an empty file, not a prefsched session database",
            args.db.display()
        )));
    }
    let result = run_on(args);
    // A new database that ends up holding no session (bad settings, a bad instance) is not
    // left behind.
    if result.is_err() && !existed {
        let empty = Store::open(&args.db)
            .and_then(|s| s.list())
            .is_ok_and(|l| l.is_empty());
        if empty {
            for suffix in ["", "-wal", "-shm"] {
                let mut p = args.db.clone().into_os_string();
                p.push(suffix);
                let _ = std::fs::remove_file(p);
            }
        }
    }
    result
}

fn run_on(args: &SessionArgs) -> Result<ExitCode> {
    let store = Store::open(&args.db).map_err(session_error)?;
    if args.list {
        let list = store.list().map_err(session_error)?;
        if list.is_empty() {
            outln!("no sessions in {}", args.db.display());
        }
        for s in list {
            // The pick as the session numbered it: schedule N of the round's shown ones.
            let picked = s.chosen.map(|c| {
                let shown = store.load(s.id).ok().and_then(|session| {
                    let r = session.rounds().get(c.round)?;
                    r.shown.iter().position(|x| x.plan == c.plan)
                });
                match shown {
                    Some(k) => format!(", picked schedule {} of round {}", k + 1, c.round),
                    None => format!(", picked a plan of round {}", c.round),
                }
            });
            outln!(
                "session {}: {} — {}, {} in force{}",
                s.id,
                s.name,
                prefsched_model::words::count(s.rounds, "round"),
                prefsched_model::words::count(s.active_preferences, "preference"),
                picked.unwrap_or_default()
            );
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(id) = &args.replay {
        return replay_session(&store, id, args);
    }
    let mut session = match (&args.resume, &args.instance) {
        (Some(id), _) => {
            let id: SessionId = id.parse().map_err(session_error)?;
            let mut s = store.load(id).map_err(session_error)?;
            if args.round.any() {
                let settings = args.round.apply(s.settings().clone());
                s.set_settings(settings).map_err(session_error)?;
            }
            s
        }
        (None, Some(path)) => {
            let problem = load(path)?;
            let settings = args.round.apply(Settings::default());
            store
                .create(&problem, settings, &problem.name)
                .map_err(session_error)?
        }
        (None, None) => return Err(bad("give an INSTANCE file or --resume ID")),
    };
    let (backend, note) = backend_for(session.settings().backend)?;
    if let Some(note) = note {
        eprintln!("{note}");
    }
    let (translator, llm) = args.translator.build()?;
    let translator_name = llm.map_or_else(|| "offline".to_string(), |c| c.name());
    let feature = crate::color_feature(session.problem(), args.color_by.clone())?;
    let color =
        !args.no_color && std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    install_ctrl_c();
    let key = ColorKey::new(session.problem(), feature.as_deref());
    let mut ui = Ui {
        backend,
        translator,
        translator_name,
        key,
        text: TextOptions {
            width: output::terminal_width().saturating_sub(12).clamp(40, 160),
            color,
        },
        db: args.db.clone(),
        details: false,
    };
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    ui.repl(&mut session, &mut input, &mut out)?;
    Ok(ExitCode::SUCCESS)
}

/// `--replay ID`: every stored round again, compared with what was stored.
fn replay_session(store: &Store, id: &str, args: &SessionArgs) -> Result<ExitCode> {
    let id: SessionId = id.parse().map_err(session_error)?;
    let session = store.load(id).map_err(session_error)?;
    let choice = args.round.backend.unwrap_or(session.settings().backend);
    let (backend, note) = backend_for(choice)?;
    if let Some(note) = note {
        eprintln!("{note}");
    }
    let bar = progress_bar();
    let report = prefsched_session::replay(store, id, backend.as_ref(), &mut |round, ev| {
        progress(&bar, round, &ev)
    });
    bar.finish_and_clear();
    let report = report.map_err(session_error)?;
    if report.rounds.is_empty() {
        outln!("session {id} has no rounds yet: nothing to replay");
        return Ok(ExitCode::SUCCESS);
    }
    for r in &report.rounds {
        match (&r.skipped, &r.difference) {
            (Some(why), _) => outln!("round {}: not compared: {why}", r.index),
            (None, None) => outln!(
                "round {}: the same {}",
                r.index,
                prefsched_model::words::count(r.plans.0, "plan")
            ),
            (None, Some(d)) => outln!("round {}: DIFFERENT: {d}", r.index),
        }
    }
    Ok(if report.identical() {
        outln!("session {id} replays to the same plans");
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// What the loop needs besides the session.
struct Ui {
    backend: Box<dyn Backend>,
    translator: Box<dyn Translator>,
    translator_name: String,
    key: ColorKey,
    text: TextOptions,
    db: PathBuf,
    /// Whether the solver's arithmetic (λ, cost) is shown.
    details: bool,
}

/// A rule said (or made hard) after the pick can rule it out: say so at once.
fn tell_pick_breaks(session: &Session, out: &mut dyn Write) -> Result<()> {
    for broken in session.pick_breaks() {
        writeln!(out, "Note: your pick breaks the rule {broken}.")?;
    }
    Ok(())
}

/// The index of preference `n` as the person numbers them (from 1), when it is in force.
fn in_force(session: &Session, n: usize) -> Result<usize> {
    let i = n
        .checked_sub(1)
        .context("preferences are numbered from 1")?;
    if !session.preferences().get(i).is_some_and(|p| p.active) {
        // The round table's P numbers count the preferences of that round; commands take the
        // numbers in brackets, which stay put after a removal: say which is which.
        let active: Vec<String> = session
            .active()
            .map(|p| format!("[{}]", p.index + 1))
            .collect();
        let p_n = session
            .rounds()
            .last()
            .and_then(|r| r.preferences.get(i))
            .filter(|p| p.entry != i)
            .filter(|p| session.preferences().get(p.entry).is_some_and(|e| e.active))
            .map(|p| format!("; P{n} of the last round is [{}]", p.entry + 1))
            .unwrap_or_default();
        if active.is_empty() {
            anyhow::bail!("no preference [{n}] in force: none is in force");
        }
        anyhow::bail!(
            "no preference [{n}] in force: the numbers in brackets are {}{p_n} (type list to \
             see them)",
            active.join(", ")
        );
    }
    Ok(i)
}

/// Errors that the person can fix at the prompt (printed, then the loop goes on).
fn recoverable(e: &SessionError) -> bool {
    !matches!(
        e,
        SessionError::Database(_) | SessionError::Corrupt(_) | SessionError::SchemaTooNew { .. }
    )
}

impl Ui {
    fn repl(
        &mut self,
        session: &mut Session,
        input: &mut dyn BufRead,
        out: &mut dyn Write,
    ) -> Result<()> {
        writeln!(out, "{}", describe(session.problem()))?;
        writeln!(
            out,
            "session {} ({}) in {}: {} round{} so far. Type help for the commands.",
            session.id(),
            session.name(),
            self.db.display(),
            session.rounds().len(),
            if session.rounds().len() == 1 { "" } else { "s" }
        )?;
        if let Some(r) = session.rounds().last() {
            self.print_round(session, r, out)?;
        }
        if let Some(p) = session.pending() {
            writeln!(out, "Still waiting for your answer on {:?}:", p.text)?;
            writeln!(out, "{}", p.summary())?;
            if self.ask(session, &p, input, out)? {
                return self.farewell(session, out);
            }
        }
        loop {
            write!(out, "> ")?;
            out.flush()?;
            let Some(line) = read_line(input)? else {
                writeln!(out)?;
                break;
            };
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            match Cmd::parse(line) {
                Some(Cmd::Quit) => break,
                Some(cmd) => {
                    if let Err(e) = self.exec(session, cmd, out) {
                        match e.downcast::<SessionError>() {
                            Ok(e) if recoverable(&e) => writeln!(out, "error: {e}")?,
                            Ok(e) => return Err(e.into()),
                            Err(e) => writeln!(out, "error: {e:#}")?,
                        }
                    }
                }
                None => {
                    if self.sentence(session, line, input, out)? {
                        break;
                    }
                }
            }
        }
        self.farewell(session, out)
    }

    /// The last line: where the session is kept and how to go on with it.
    fn farewell(&self, session: &Session, out: &mut dyn Write) -> Result<()> {
        writeln!(
            out,
            "Session {} is saved in {}; continue with: prefsched session --db {} --resume {}",
            session.id(),
            self.db.display(),
            self.db.display(),
            session.id()
        )?;
        Ok(())
    }

    /// A sentence said: its reading, then the question whether to add it. `true` when the
    /// person ended the session at the question.
    fn sentence(
        &mut self,
        session: &mut Session,
        text: &str,
        input: &mut dyn BufRead,
        out: &mut dyn Write,
    ) -> Result<bool> {
        match session.say(text, self.translator.as_ref(), &self.translator_name) {
            Ok(p) => {
                writeln!(out, "{}", p.summary())?;
                for note in session.notes(&p) {
                    writeln!(out, "{note}")?;
                }
                self.ask(session, &p, input, out)
            }
            Err(e) if recoverable(&e) => {
                writeln!(out, "Sorry: {e}")?;
                writeln!(out, "(Nothing was added. Type help for the commands.)")?;
                Ok(false)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Ask whether to add a pending preference, until answered. `quit` or the end of input
    /// leaves it pending, to be asked again on --resume, and ends the session (`true`).
    fn ask(
        &mut self,
        session: &mut Session,
        p: &Pending,
        input: &mut dyn BufRead,
        out: &mut dyn Write,
    ) -> Result<bool> {
        loop {
            write!(
                out,
                "Add it? [y]es / [n]o / a weight (e.g. 3) / hard / soft: "
            )?;
            out.flush()?;
            let Some(answer) = read_line(input)? else {
                writeln!(out, "\n(left unanswered; asked again when you resume)")?;
                return Ok(true);
            };
            let answer = answer.trim().to_lowercase();
            let result = match answer.as_str() {
                "quit" | "exit" | "q" => {
                    writeln!(out, "(left unanswered; asked again when you resume)")?;
                    return Ok(true);
                }
                "" | "y" | "yes" => session.confirm(p.utterance, None, None).map(Some),
                "n" | "no" => session.reject(p.utterance).map(|_| None),
                "hard" => session.confirm(p.utterance, None, Some(true)).map(Some),
                "soft" => session.confirm(p.utterance, None, Some(false)).map(Some),
                a => match a.trim_start_matches("weight").trim().parse::<i64>() {
                    Ok(w) => session.confirm(p.utterance, Some(w), None).map(Some),
                    Err(_) => {
                        writeln!(
                            out,
                            "Please answer y, n, a weight, hard or soft. (quit leaves it \
                             unanswered: it is asked again when you resume.)"
                        )?;
                        continue;
                    }
                },
            };
            match result {
                Ok(Some(entries)) => {
                    for e in entries {
                        let entry = &session.preferences()[e];
                        writeln!(out, "Added [{}] {}", e + 1, entry.echo)?;
                    }
                    tell_pick_breaks(session, out)?;
                    writeln!(out, "Type run for the next round, or say more.")?;
                    return Ok(false);
                }
                Ok(None) => {
                    writeln!(out, "Not added.")?;
                    return Ok(false);
                }
                Err(e @ SessionError::BadInput(_)) => writeln!(out, "{e}")?,
                Err(e) => return Err(e.into()),
            }
        }
    }

    fn last_round<'s>(&self, session: &'s Session) -> Result<&'s Round> {
        session
            .rounds()
            .last()
            .ok_or_else(|| anyhow::anyhow!("no round yet: type run first"))
    }

    fn shown_index(&self, round: &Round, n: usize) -> Result<usize> {
        if n == 0 || n > round.shown.len() {
            anyhow::bail!(
                "round {} shows schedules 1 to {}",
                round.index,
                round.shown.len()
            );
        }
        Ok(n - 1)
    }

    fn exec(&mut self, session: &mut Session, cmd: Cmd, out: &mut dyn Write) -> Result<()> {
        match cmd {
            Cmd::Help => writeln!(out, "{HELP}")?,
            Cmd::Quit => {}
            Cmd::Usage(how) => writeln!(out, "usage: {how}")?,
            Cmd::Run => self.run_round(session, out)?,
            Cmd::Show(n) => {
                let r = self.last_round(session)?;
                let i = match n {
                    Some(n) => self.shown_index(r, n)?,
                    None => r.representative().unwrap_or(0),
                };
                self.print_gantt(session, r, i, out)?;
            }
            Cmd::Why(n) => {
                let r = self.last_round(session)?;
                let i = self.shown_index(r, n)?;
                if r.preferences.is_empty() {
                    // The round's plans were made before anything was said; what is in
                    // force now counts from the next run.
                    let now = session.active().count();
                    if now == 0 {
                        writeln!(
                            out,
                            "No preferences in force: schedule {n} is as short as any."
                        )?;
                    } else {
                        writeln!(
                            out,
                            "Round {} was made before any preference was in force, so there \
                             is nothing to weigh in schedule {n} yet. Type run to make plans with \
                             the {} in force now, then ask why again.",
                            r.index,
                            prefsched_model::words::count(now, "preference")
                        )?;
                    }
                } else {
                    writeln!(
                        out,
                        "Re-solving without each preference (a few seconds each)…"
                    )?;
                    let w = prefsched_session::why(
                        session.problem(),
                        r,
                        r.shown[i].plan,
                        self.backend.as_ref(),
                        None,
                    )?;
                    let words = satisfaction_words(r, &w.satisfaction);
                    writeln!(
                        out,
                        "Schedule {n}: makespan {}{}{words}",
                        w.makespan,
                        if words.is_empty() { "" } else { "; " },
                    )?;
                    for line in &w.lines {
                        writeln!(out, "  {line}")?;
                    }
                }
            }
            Cmd::Details => {
                self.details = !self.details;
                writeln!(
                    out,
                    "The solver's arithmetic is {}{}",
                    if self.details { "shown" } else { "hidden" },
                    if session.rounds().is_empty() {
                        " from the first round on."
                    } else {
                        ":"
                    }
                )?;
                // Shown at once on the last round's schedules, not only at the next command.
                if let Some(r) = session.rounds().last() {
                    self.print_round(session, r, out)?;
                }
            }
            Cmd::Schedules => {
                let r = self.last_round(session)?;
                self.print_round(session, r, out)?;
            }
            Cmd::Pick(n) => {
                let r = self.last_round(session)?;
                let i = self.shown_index(r, n)?;
                let (round, plan, makespan) = (r.index, r.shown[i].plan, r.shown[i].makespan);
                session.pick(round, plan)?;
                writeln!(
                    out,
                    "Picked schedule {n} of round {round} (makespan {makespan}). save FILE writes it as JSON."
                )?;
            }
            Cmd::List => {
                let active: Vec<_> = session.active().collect();
                if active.is_empty() {
                    writeln!(out, "No preferences in force.")?;
                }
                for p in active {
                    writeln!(
                        out,
                        "[{}] {}  (from {:?})",
                        p.index + 1,
                        p.echo,
                        p.preference.origin
                    )?;
                }
            }
            Cmd::Undo => match session.undo()? {
                Some(i) => writeln!(out, "Removed [{}] {}", i + 1, session.preferences()[i].echo)?,
                None => writeln!(out, "Nothing to undo: no preference in force.")?,
            },
            Cmd::Remove(n) => {
                let i = in_force(session, n)?;
                session.remove_preference(i)?;
                writeln!(out, "Removed [{n}] {}", session.preferences()[i].echo)?;
            }
            Cmd::Edit(n, w, hard) => {
                let i = in_force(session, n)?;
                session.edit_preference(i, Some(w), hard)?;
                writeln!(out, "[{n}] {}", session.preferences()[i].echo)?;
                tell_pick_breaks(session, out)?;
            }
            Cmd::Export(path) => {
                let doc = session.export_json();
                output::write_atomic(&path, serde_json::to_string_pretty(&doc)?.as_bytes())?;
                writeln!(out, "wrote {}", path.display())?;
            }
            Cmd::Save(path) => match session.chosen_json() {
                Some(doc) => {
                    output::write_atomic(&path, serde_json::to_string_pretty(&doc)?.as_bytes())?;
                    writeln!(out, "wrote {}", path.display())?;
                }
                None => writeln!(out, "Nothing picked yet: pick N first.")?,
            },
        }
        Ok(())
    }

    fn run_round(&mut self, session: &mut Session, out: &mut dyn Write) -> Result<()> {
        let stop = StopToken::new();
        if let Ok(mut g) = CURRENT.lock() {
            *g = Some(stop.clone());
        }
        let bar = progress_bar();
        let index = session.rounds().len();
        let result = session.run_round(self.backend.as_ref(), Some(&stop), &mut |ev| {
            progress(&bar, index, &ev)
        });
        bar.finish_and_clear();
        if let Ok(mut g) = CURRENT.lock() {
            *g = None;
        }
        let round = match result {
            Err(SessionError::Plan(PlanError::NoPlan {
                status: Status::Infeasible,
            })) => {
                writeln!(
                    out,
                    "No plan meets the preferences in force within the bound."
                )?;
                let found = prefsched_session::hard_conflict(
                    session.problem(),
                    session.settings(),
                    &session.in_force(),
                    self.backend.as_ref(),
                )?;
                if let Some(msg) = found {
                    writeln!(out, "{msg}")?;
                }
                writeln!(out, "(edit N W soft, remove N or undo, then run again)")?;
                return Ok(());
            }
            other => other?.clone(),
        };
        self.print_round(session, &round, out)
    }
}
