//! What an experiment is: its name on the command line, the conditions (strategy sets) it
//! compares, how its figure groups them into panels, and the paper's figures to compare with.
//!
//! Everything else (seeds, parallel runs, files, tables, figures, merges) is the same for
//! every experiment, so adding one, such as section 5.2's taught strategies, means adding a
//! constructor here and listing it in `Experiment::all`; the robot's side of it is the
//! `Runner` the command hands in.

use serde::Serialize;

use crate::strategy::StrategySet;

/// One experiment of the paper.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// The name on the command line, `tern experiment NAME`, and in summary.json.
    pub name: &'static str,
    /// A title for tables and figures.
    pub title: &'static str,
    /// The sets run when the command line names none, in order.
    pub sets: Vec<StrategySet>,
    /// Find requests per seed when the command line does not say.
    pub requests: u32,
    /// The chance that each object and person moves after a request, when not given.
    pub move_probability: f64,
    /// The figure's panels, left to right.
    pub panels: Vec<Panel>,
    /// The paper's results for some of the sets.
    pub references: Vec<Reference>,
}

/// One panel of an experiment's figure: sets in the order they are drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: &'static str,
    pub sets: Vec<StrategySet>,
}

/// What the paper reports for one set (for its single sequence of requests).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reference {
    pub set: StrategySet,
    /// Requests satisfied.
    pub successes: u32,
    /// Requests made.
    pub requests: u32,
    /// Mean rooms searched over the successful requests.
    pub rooms: f64,
    /// A remark on where the figure comes from, printed under the table.
    pub note: Option<&'static str>,
}

impl Experiment {
    /// Section 5.1, Figure 7: the find-strategy families added from the most specific (S) to
    /// the most general (E), and the other way round.
    pub fn strategies() -> Experiment {
        let sets = |labels: &[&str]| -> Vec<StrategySet> {
            labels
                .iter()
                .map(|label| label.parse().expect("the experiment's sets are valid"))
                .collect()
        };
        let reference = |label: &str, successes, rooms, note| Reference {
            set: label.parse().expect("the experiment's sets are valid"),
            successes,
            requests: 20,
            rooms,
            note,
        };
        Experiment {
            name: "strategies",
            title: "Comparing finding strategies (section 5.1, Figure 7)",
            sets: sets(&["S", "S+L", "S+L+E", "E", "E+L", "E+L+S"]),
            requests: 20,
            move_probability: 0.2,
            panels: vec![
                Panel { title: "Most specific first", sets: sets(&["S", "S+L", "S+L+E"]) },
                Panel { title: "Most general first", sets: sets(&["E", "E+L", "E+L+S"]) },
            ],
            references: vec![
                reference("S", 2, 1.50, None),
                reference("S+L", 14, 2.28, None),
                reference("S+L+E", 20, 3.75, None),
                reference("E", 20, 6.30, None),
                reference("E+L", 20, 4.15, Some("Figure 7 labels this set L+E")),
                reference(
                    "E+L+S",
                    20,
                    3.75,
                    Some("the paper gives S+L+E's numbers: the same families, added the other way"),
                ),
            ],
        }
    }

    /// Every experiment the command knows.
    pub fn all() -> Vec<Experiment> {
        vec![Experiment::strategies()]
    }

    /// The experiment of this name.
    pub fn named(name: &str) -> Option<Experiment> {
        Experiment::all().into_iter().find(|experiment| experiment.name == name)
    }

    /// The paper's figure for a set: the reference written the same way, or else one with the
    /// same families (so `L+E` finds the paper's `E+L`).
    pub fn reference(&self, set: &StrategySet) -> Option<&Reference> {
        self.references
            .iter()
            .find(|reference| &reference.set == set)
            .or_else(|| self.references.iter().find(|reference| reference.set.same_families(set)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_are_found_by_families() {
        let experiment = Experiment::strategies();
        let label_of = |text: &str| {
            let set: StrategySet = text.parse().unwrap();
            experiment.reference(&set).map(|reference| reference.set.label())
        };
        assert_eq!(label_of("S+L"), Some("S+L".into()));
        assert_eq!(label_of("L+E"), Some("E+L".into()));
        assert_eq!(label_of("S+L+E"), Some("S+L+E".into()));
        assert_eq!(label_of("E+L+S"), Some("E+L+S".into()));
        assert_eq!(label_of("L+S+E"), Some("S+L+E".into()));
        assert_eq!(label_of("S+I"), None);
    }

    #[test]
    fn every_panel_set_is_run_by_default() {
        for experiment in Experiment::all() {
            for panel in &experiment.panels {
                for set in &panel.sets {
                    assert!(experiment.sets.contains(set), "{} in {}", set, experiment.name);
                }
            }
            assert_eq!(Experiment::named(experiment.name).as_ref(), Some(&experiment));
        }
        assert_eq!(Experiment::named("nothing"), None);
    }
}
