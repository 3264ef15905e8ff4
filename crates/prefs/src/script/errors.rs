//! Script errors: what went wrong and where, from rhai's parse and evaluation errors.

use rhai::{EvalAltResult, ParseErrorType, Position};

use super::sandbox::*;
use super::*;

/// What went wrong in a script, and where.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}{kind}", at(*line, *column))]
pub struct ScriptError {
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// 1-based column, when known.
    pub column: Option<usize>,
    /// What is wrong.
    pub kind: ScriptErrorKind,
}

pub(super) fn at(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!("line {l}, column {c}: "),
        (Some(l), None) => format!("line {l}: "),
        _ => String::new(),
    }
}

/// The kinds of script failure.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ScriptErrorKind {
    /// The script does not parse.
    #[error("syntax error: {0}")]
    Syntax(String),
    /// Something the sandbox forbids (`eval`, `import`, …).
    #[error("not allowed in a preference script: {0}")]
    NotAllowed(String),
    /// A function that does not exist here (files, clock, network and printing are not
    /// available).
    #[error(
        "no function {0} in the sandbox (no files, clock, network or modules); the primitives \
         are initialize, tasks, task, get_task_variables, start, end, before, horizon, \
         create_slack_variable, add_equality, add_abs_equality, add_max_equality, \
         add_min_equality, abs, max, min, sum, apply_constraint"
    )]
    UnknownFunction(String),
    /// The operations limit was reached.
    #[error("stopped after {0} operations: the script runs too long (an endless loop?)")]
    Operations(u64),
    /// The wall-clock limit was reached.
    #[error("stopped after {0} ms: the script runs too long")]
    Time(u64),
    /// A string, array, map or penalty expression grew past its limit.
    #[error("too large: {0}")]
    Size(String),
    /// Calls or expressions nested too deeply.
    #[error("nested too deeply: {0}")]
    Depth(String),
    /// Any other failure while running, including the primitives' own errors.
    #[error("{0}")]
    Runtime(String),
    /// The script ran but recorded nothing.
    #[error("the script states no preference: call apply_constraint(…) at least once")]
    Empty,
}

impl ScriptError {
    pub(super) fn new(pos: Position, kind: ScriptErrorKind) -> ScriptError {
        ScriptError {
            line: pos.line(),
            column: pos.position(),
            kind,
        }
    }

    pub(super) fn at_line(line: usize, kind: ScriptErrorKind) -> ScriptError {
        ScriptError {
            line: (line > 0).then_some(line),
            column: None,
            kind,
        }
    }
}

pub(super) fn parse_kind(kind: ParseErrorType, limits: &ScriptLimits) -> ScriptErrorKind {
    match kind {
        ParseErrorType::ExprTooDeep => ScriptErrorKind::Depth(format!(
            "expressions nested more than {} levels",
            limits.max_expr_depth.0
        )),
        ParseErrorType::LiteralTooLarge(what, max) => {
            ScriptErrorKind::Size(format!("{what} longer than {max}"))
        }
        ParseErrorType::Reserved(word) if word == "import" || word == "export" => {
            ScriptErrorKind::NotAllowed(format!("`{word}` (scripts cannot load modules)"))
        }
        ParseErrorType::Reserved(word) if word == "eval" => {
            ScriptErrorKind::NotAllowed("`eval` (scripts cannot run code from strings)".into())
        }
        other => {
            let text = other.to_string();
            if text.contains("'eval'") || text.contains("`eval`") {
                ScriptErrorKind::NotAllowed("`eval` (scripts cannot run code from strings)".into())
            } else if text.contains("'import'") || text.contains("'export'") {
                ScriptErrorKind::NotAllowed("`import` (scripts cannot load modules)".into())
            } else {
                ScriptErrorKind::Syntax(text)
            }
        }
    }
}

/// Whether the parse error at `pos` is just after `digit.` followed by a digit, as in `1.5`.
pub(super) fn after_decimal_point(source: &str, pos: Position) -> bool {
    let (Some(line), Some(col)) = (pos.line(), pos.position()) else {
        return false;
    };
    let Some(text) = source.lines().nth(line - 1) else {
        return false;
    };
    let chars: Vec<char> = text.chars().collect();
    chars
        .windows(3)
        .skip(col.saturating_sub(4))
        .take(4)
        .any(|w| w[0].is_ascii_digit() && w[1] == '.' && w[2].is_ascii_digit())
}

pub(super) fn eval_error(mut err: EvalAltResult, limits: &ScriptLimits) -> ScriptError {
    // An error inside a script-defined function: report the inner one, where it happened.
    while let EvalAltResult::ErrorInFunctionCall(_, _, inner, _) = err {
        err = *inner;
    }
    let pos = err.take_position();
    let kind = match err {
        EvalAltResult::ErrorParsing(kind, _) => parse_kind(kind, limits),
        EvalAltResult::ErrorTooManyOperations(_) => {
            ScriptErrorKind::Operations(limits.max_operations)
        }
        EvalAltResult::ErrorTerminated(..) => {
            ScriptErrorKind::Time(limits.max_time.as_millis() as u64)
        }
        EvalAltResult::ErrorDataTooLarge(what, _)
            if what.starts_with(NODES_MESSAGE) || what.contains("entries and characters") =>
        {
            ScriptErrorKind::Size(what)
        }
        EvalAltResult::ErrorDataTooLarge(what, _) => ScriptErrorKind::Size(format!(
            "{what} (limits: strings {} characters, arrays {} elements, maps {} entries)",
            limits.max_string_size, limits.max_array_size, limits.max_map_size
        )),
        EvalAltResult::ErrorStackOverflow(_) => ScriptErrorKind::Depth(format!(
            "more than {} nested function calls",
            limits.max_call_levels
        )),
        EvalAltResult::ErrorFunctionNotFound(sig, _) => {
            if sig.starts_with("eval ") || sig.starts_with("eval(") {
                ScriptErrorKind::NotAllowed("`eval` (scripts cannot run code from strings)".into())
            } else {
                ScriptErrorKind::UnknownFunction(sig)
            }
        }
        EvalAltResult::ErrorRuntime(msg, _) => ScriptErrorKind::Runtime(msg.to_string()),
        other => ScriptErrorKind::Runtime(other.to_string()),
    };
    ScriptError::new(pos, kind)
}
