//! The scheduling problem: agents, tasks with features, the HTN and the precedences.

use std::collections::BTreeMap;
use std::fmt;

use crate::vocabulary::Vocabulary;

/// The value of one task feature.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FeatureValue {
    /// A string value, e.g. an assembly colour.
    Str(String),
    /// A boolean flag, e.g. "needs a low-stock part".
    Bool(bool),
    /// An integer value.
    Int(i64),
}

impl fmt::Display for FeatureValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FeatureValue::Str(s) => f.write_str(s),
            FeatureValue::Bool(b) => write!(f, "{b}"),
            FeatureValue::Int(i) => write!(f, "{i}"),
        }
    }
}

/// What kind of agent does a task.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum AgentKind {
    /// A person.
    Human,
    /// A robot.
    Robot,
    /// Any other kind, by its name in the instance.
    Other(String),
}

impl AgentKind {
    /// The kind as written in the instance format: `"human"`, `"robot"` or the other name.
    pub fn as_str(&self) -> &str {
        match self {
            AgentKind::Human => "human",
            AgentKind::Robot => "robot",
            AgentKind::Other(name) => name,
        }
    }

    /// The kind for a name in the instance format (`"human"`, `"robot"`, anything else).
    /// Case and surrounding spaces do not matter for the two known kinds: "Human" is a
    /// person (it was silently another kind, so "my tasks" found no human).
    pub fn from_name(name: &str) -> AgentKind {
        let known = name.trim().to_lowercase();
        match known.as_str() {
            "human" => AgentKind::Human,
            "robot" => AgentKind::Robot,
            _ => AgentKind::Other(name.to_string()),
        }
    }
}

impl fmt::Display for AgentKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An agent (the human or a robot) that does tasks one at a time.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Agent {
    /// Unique id, e.g. `"robot1"`.
    pub id: String,
    /// Human, robot or other.
    pub kind: AgentKind,
}

/// A task with a fixed agent and processing time.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Task {
    /// Unique id, e.g. `"t0"`.
    pub id: String,
    /// Index into [`Problem::agents`] of the agent that does it.
    pub agent: usize,
    /// Processing time, ≥ 0. A task of duration 0 is a milestone: it happens at an instant,
    /// takes part in precedences (its end is its start) and does not occupy its agent, so it
    /// may sit anywhere on the agent's lane, even inside another of its tasks (the no-overlap
    /// of eq. 6 is over the tasks of positive duration; the checker and both backends agree).
    pub duration: i64,
    /// Named features (for preferences and selection).
    pub features: BTreeMap<String, FeatureValue>,
}

/// A node of the hierarchical task network.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HtnNode {
    /// A leaf: index into [`Problem::tasks`].
    Task(usize),
    /// Children run one after another: every leaf of child k precedes every leaf of child k+1.
    Sequential {
        /// Optional name of the node.
        name: Option<String>,
        /// Children, in order.
        children: Vec<HtnNode>,
    },
    /// Children run concurrently (no ordering among them).
    Parallel {
        /// Optional name of the node.
        name: Option<String>,
        /// Children.
        children: Vec<HtnNode>,
    },
}

impl HtnNode {
    /// The name of an inner node (`None` for leaves and unnamed nodes).
    pub fn name(&self) -> Option<&str> {
        match self {
            HtnNode::Task(_) => None,
            HtnNode::Sequential { name, .. } | HtnNode::Parallel { name, .. } => name.as_deref(),
        }
    }

    /// The children of an inner node (empty for a leaf).
    pub fn children(&self) -> &[HtnNode] {
        match self {
            HtnNode::Task(_) => &[],
            HtnNode::Sequential { children, .. } | HtnNode::Parallel { children, .. } => children,
        }
    }

    /// The task indices of all leaves below this node, left to right.
    pub fn leaves(&self) -> Vec<usize> {
        let mut out = Vec::new();
        self.collect_leaves(&mut out);
        out
    }

    fn collect_leaves(&self, out: &mut Vec<usize>) {
        match self {
            HtnNode::Task(t) => out.push(*t),
            _ => self.children().iter().for_each(|c| c.collect_leaves(out)),
        }
    }
}

/// A validated scheduling problem.
///
/// Invariants (guaranteed by [`crate::parse_problem`]): ids are unique, indices are in range,
/// durations are non-negative and the precedences are acyclic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Instance name.
    pub name: String,
    /// The agents.
    pub agents: Vec<Agent>,
    /// The tasks.
    pub tasks: Vec<Task>,
    /// The hierarchical task network, if the instance has one.
    pub htn: Option<HtnNode>,
    /// Transitive reduction of all precedence pairs (explicit + HTN-derived), as (before, after)
    /// task indices, sorted, deduplicated.
    pub precedences: Vec<(usize, usize)>,
    /// Number of distinct precedence pairs before reduction: the explicit pairs ∪, for each
    /// sequential HTN node and each pair of consecutive children k, k+1, leaves(k) × leaves(k+1).
    /// This is not the size of the transitive closure.
    pub precedence_count_full: usize,
    /// The cell's own words for features and values (the instance's optional `vocabulary`
    /// section; empty without one).
    pub vocabulary: Vocabulary,
}

impl Problem {
    /// Index of the task with this id.
    pub fn task_index(&self, id: &str) -> Option<usize> {
        self.tasks.iter().position(|t| t.id == id)
    }

    /// Index of the agent with this id.
    pub fn agent_index(&self, id: &str) -> Option<usize> {
        self.agents.iter().position(|a| a.id == id)
    }

    /// Indices of the tasks done by this agent, in task order.
    pub fn tasks_of_agent(&self, agent: usize) -> Vec<usize> {
        (0..self.tasks.len())
            .filter(|&i| self.tasks[i].agent == agent)
            .collect()
    }

    /// All feature names, in order of first appearance over the tasks (a task keeps its
    /// features sorted by name, so within one task the order is alphabetical).
    pub fn feature_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for name in self.tasks.iter().flat_map(|t| t.features.keys()) {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
        names
    }

    /// Sum of all durations: a trivial upper bound on the optimal makespan.
    pub fn horizon(&self) -> i64 {
        self.tasks.iter().map(|t| t.duration).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(id: &str, agent: usize, duration: i64, features: &[(&str, FeatureValue)]) -> Task {
        Task {
            id: id.to_string(),
            agent,
            duration,
            features: features
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect(),
        }
    }

    fn sample() -> Problem {
        Problem {
            name: "p".into(),
            agents: vec![
                Agent {
                    id: "human".into(),
                    kind: AgentKind::Human,
                },
                Agent {
                    id: "robot1".into(),
                    kind: AgentKind::Robot,
                },
            ],
            tasks: vec![
                task("a", 1, 3, &[("zeta", FeatureValue::Bool(true))]),
                task("b", 0, 4, &[("alpha", FeatureValue::Int(2))]),
                task("c", 1, 5, &[("zeta", FeatureValue::Bool(false))]),
            ],
            htn: None,
            precedences: vec![],
            precedence_count_full: 0,
            vocabulary: Vocabulary::default(),
        }
    }

    #[test]
    fn lookups() {
        let p = sample();
        assert_eq!(p.task_index("c"), Some(2));
        assert_eq!(p.task_index("x"), None);
        assert_eq!(p.agent_index("robot1"), Some(1));
        assert_eq!(p.agent_index("robot2"), None);
        assert_eq!(p.tasks_of_agent(1), vec![0, 2]);
        assert_eq!(p.tasks_of_agent(0), vec![1]);
        assert_eq!(p.horizon(), 12);
        assert_eq!(p.feature_names(), vec!["zeta", "alpha"]);
    }

    #[test]
    fn feature_display() {
        assert_eq!(FeatureValue::Str("red".into()).to_string(), "red");
        assert_eq!(FeatureValue::Bool(false).to_string(), "false");
        assert_eq!(FeatureValue::Int(-7).to_string(), "-7");
    }

    #[test]
    fn agent_kind_names() {
        for name in ["human", "robot", "drone"] {
            assert_eq!(AgentKind::from_name(name).as_str(), name);
        }
        assert_eq!(
            AgentKind::from_name("drone"),
            AgentKind::Other("drone".into())
        );
    }

    #[test]
    fn htn_leaves() {
        let htn = HtnNode::Sequential {
            name: Some("s".into()),
            children: vec![
                HtnNode::Task(2),
                HtnNode::Parallel {
                    name: None,
                    children: vec![HtnNode::Task(0), HtnNode::Task(1)],
                },
            ],
        };
        assert_eq!(htn.leaves(), vec![2, 0, 1]);
        assert_eq!(htn.name(), Some("s"));
        assert_eq!(htn.children()[1].name(), None);
        assert!(HtnNode::Task(0).children().is_empty());
    }
}
