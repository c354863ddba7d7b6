//! `stats`: the run's counters as Soar's `stats` prints them, the Rete network's size, memory
//! in use, and per-decision-cycle statistics (`--max`, `--cycle`, `--cycle-csv`).

use serde_json::json;
use tern_compiler::ir::RuleKind;
use tern_compiler::network::NodeKind;

use super::spec::Parsed;
use crate::session::{CommandError, Session};

/// What one decision cycle did, measured by the session for every decision it runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleSample {
    /// The decision cycle's number, as the trace shows it.
    pub cycle: u64,
    pub seconds: f64,
    pub firings: u64,
    pub wme_changes: u64,
    /// Working-memory size at the end of the cycle.
    pub wm_size: u64,
}

/// The largest single decision cycles by time, WME changes and firings, kept for
/// `stats --max` whether or not every cycle is tracked (as Soar keeps them).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CycleMaxima {
    pub time: Option<CycleSample>,
    pub wme_changes: Option<CycleSample>,
    pub firings: Option<CycleSample>,
}

impl CycleMaxima {
    /// Takes in one cycle; a tie keeps the earlier cycle.
    pub fn record(&mut self, sample: CycleSample) {
        let larger = |kept: &mut Option<CycleSample>, key: fn(&CycleSample) -> f64| {
            if kept.is_none_or(|kept| key(&sample) > key(&kept)) {
                *kept = Some(sample);
            }
        };
        larger(&mut self.time, |s| s.seconds);
        larger(&mut self.wme_changes, |s| s.wme_changes as f64);
        larger(&mut self.firings, |s| s.firings as f64);
    }
}

impl Session {
    pub(crate) fn stats(&mut self, parsed: &Parsed) -> Result<(), CommandError> {
        let sort = match parsed.value("sort") {
            Some(text) => {
                Some(text.parse::<i32>().ok().filter(|n| n.abs() <= 4).ok_or_else(|| {
                    parsed.error(format!(
                        "`{text}` is not a column; give 0 to 4, negative for descending"
                    ))
                })?)
            }
            None => None,
        };
        let mut shown = false;
        for (option, _) in &parsed.options {
            match *option {
                "rete" => self.stats_rete(),
                "memory" => self.stats_memory(),
                "max" => self.stats_max(),
                "cycle" => self.stats_cycles(false, sort.unwrap_or(0)),
                "cycle-csv" => self.stats_cycles(true, sort.unwrap_or(0)),
                "learning" => {
                    let text = self.chunk_stats();
                    self.reply(&text);
                }
                "decision" => {
                    let decisions = self.agent.stats().decisions;
                    self.reply_data(json!({ "decisions": decisions }), format!("{decisions}\n"));
                }
                "track" => {
                    self.tracking_cycles = true;
                    continue;
                }
                "stop-track" => {
                    self.tracking_cycles = false;
                    self.cycles.clear();
                    continue;
                }
                "reset" => {
                    self.cycles.clear();
                    self.maxima = CycleMaxima::default();
                    continue;
                }
                "sort" => continue,
                _ => self.stats_system(),
            }
            shown = true;
        }
        if !shown
            && !parsed
                .options
                .iter()
                .any(|(option, _)| matches!(*option, "track" | "stop-track" | "reset"))
        {
            self.stats_system();
        }
        Ok(())
    }

    fn stats_system(&mut self) {
        let stats = self.agent.stats().clone();
        let productions = self.agent.productions();
        let defaults = productions.count_of(RuleKind::Default);
        let chunks = productions.count_of(RuleKind::Chunk);
        let justifications = productions.count_of(RuleKind::Justification);
        let users = productions.count() - defaults - chunks - justifications;
        let msec = self.kernel_time.as_secs_f64() * 1000.0;
        let per = |count: u64| if count == 0 { 0.0 } else { msec / count as f64 };
        let ratio = |a: u64, b: u64| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        let mean = if stats.wm_size_samples == 0 {
            0.0
        } else {
            stats.wm_size_total as f64 / stats.wm_size_samples as f64
        };
        let current = self.agent.memory().len();
        let mut text = String::new();
        text.push_str(&format!(
            "{} productions ({defaults} default, {users} user, {chunks} chunks)\n   + {justifications} justifications\n\n",
            defaults + users + chunks
        ));
        text.push_str(&format!(
            "{} decisions ({:.3} msec/decision)\n",
            stats.decisions,
            per(stats.decisions)
        ));
        text.push_str(&format!(
            "{} elaboration cycles ({:.3} ec's per dc, {:.3} msec/ec)\n",
            stats.elaboration_cycles,
            ratio(stats.elaboration_cycles, stats.decisions),
            per(stats.elaboration_cycles)
        ));
        text.push_str(&format!("{} inner elaboration cycles\n", stats.inner_elaboration_cycles));
        text.push_str(&format!(
            "{} p-elaboration cycles ({:.3} pe's per dc, {:.3} msec/pe)\n",
            stats.pe_cycles,
            ratio(stats.pe_cycles, stats.decisions),
            per(stats.pe_cycles)
        ));
        text.push_str(&format!(
            "{} production firings ({:.3} pf's per ec, {:.3} msec/pf)\n",
            stats.firings,
            ratio(stats.firings, stats.elaboration_cycles),
            per(stats.firings)
        ));
        text.push_str(&format!(
            "{} wme changes ({} additions, {} removals)\n",
            stats.wme_additions + stats.wme_removals,
            stats.wme_additions,
            stats.wme_removals
        ));
        text.push_str(&format!(
            "WM size: {current} current, {mean:.3} mean, {} maximum\n",
            stats.wm_size_max
        ));
        let json = json!({
            "productions": { "default": defaults, "user": users, "chunks": chunks, "justifications": justifications },
            "decisions": stats.decisions,
            "elaboration_cycles": stats.elaboration_cycles,
            "inner_elaboration_cycles": stats.inner_elaboration_cycles,
            "p_elaboration_cycles": stats.pe_cycles,
            "production_firings": stats.firings,
            "wme_additions": stats.wme_additions,
            "wme_removals": stats.wme_removals,
            "wm_size": { "current": current, "mean": mean, "maximum": stats.wm_size_max },
            "kernel_seconds": self.kernel_time.as_secs_f64(),
        });
        self.reply_data(json, text);
    }

    fn stats_rete(&mut self) {
        let network = self.agent.network();
        let mut counts = [0usize; 5];
        for (_, node) in network.nodes() {
            let index = match node.kind {
                NodeKind::Root => continue,
                NodeKind::Join(_) => 0,
                NodeKind::Negative(_) => 1,
                NodeKind::Ncc { .. } => 2,
                NodeKind::NccPartner { .. } => 3,
                NodeKind::Production(_) => 4,
            };
            counts[index] += 1;
        }
        let matcher = self.agent.matcher().stats();
        let names = ["join", "negative", "conjunctive negation", "cn partner", "production"];
        let mut text = String::from("Rete network:\n");
        for (name, count) in names.iter().zip(counts) {
            text.push_str(&format!("  {name:<22}{count:>8} nodes\n"));
        }
        text.push_str(&format!("  {:<22}{:>8}\n", "total beta nodes", network.node_count() - 1));
        text.push_str(&format!("  {:<22}{:>8}\n", "alpha memories", network.alpha_memory_count()));
        text.push_str(&format!("  {:<22}{:>8}\n", "productions", network.production_count()));
        text.push_str(&format!("  {:<22}{:>8}\n", "tokens", matcher.tokens));
        text.push_str(&format!("  {:<22}{:>8}\n", "most tokens", matcher.peak_tokens));
        text.push_str(&format!("  {:<22}{:>8}\n", "alpha memory entries", matcher.alpha_items));
        text.push_str(&format!("  {:<22}{:>8}\n", "negative join results", matcher.join_results));
        let json = json!({
            "nodes": {
                "join": counts[0], "negative": counts[1], "ncc": counts[2],
                "ncc_partner": counts[3], "production": counts[4],
            },
            "alpha_memories": network.alpha_memory_count(),
            "productions": network.production_count(),
            "tokens": matcher.tokens,
            "peak_tokens": matcher.peak_tokens,
            "alpha_items": matcher.alpha_items,
            "join_results": matcher.join_results,
        });
        self.reply_data(json, text);
    }

    fn stats_memory(&mut self) {
        let agent = &self.agent;
        let matcher = agent.matcher().stats();
        let rows: [(&str, usize, usize); 5] = [
            ("wmes", agent.memory().len(), std::mem::size_of::<tern_runtime::Wme>()),
            ("identifiers", agent.symbols().identifiers.len(), 24),
            ("constants", agent.symbols().constants.len(), 16),
            ("tokens", matcher.tokens, 64),
            ("alpha memory entries", matcher.alpha_items, 40),
        ];
        let mut text = String::from("Memory in use (item sizes are estimates):\n");
        let mut total = 0;
        for (name, count, size) in rows {
            total += count * size;
            text.push_str(&format!("  {name:<22}{count:>8} items {:>10} bytes\n", count * size));
        }
        text.push_str(&format!("  {:<22}{:>25} bytes\n", "total", total));
        let json = json!({
            "items": rows.iter().map(|(name, count, size)| json!({"name": name, "count": count, "bytes": count * size})).collect::<Vec<_>>(),
            "bytes": total,
        });
        self.reply_data(json, text);
    }

    fn stats_max(&mut self) {
        let CycleMaxima { time, wme_changes: changes, firings } = self.maxima;
        let row = |name: &str, value: String, sample: Option<CycleSample>| {
            format!("{name:<23}{value:>12}{:>8}\n", sample.map_or(0, |s| s.cycle))
        };
        let mut text = String::from(
            "Single decision cycle maximums:\nStat                          Value   Cycle\n",
        );
        text.push_str(&row("Time (sec)", format!("{:.6}", time.map_or(0.0, |s| s.seconds)), time));
        text.push_str(&row(
            "WM changes",
            changes.map_or(0, |s| s.wme_changes).to_string(),
            changes,
        ));
        text.push_str(&row("Firing count", firings.map_or(0, |s| s.firings).to_string(), firings));
        let sample_json = |sample: Option<CycleSample>, value: serde_json::Value| json!({ "value": value, "cycle": sample.map(|s| s.cycle) });
        let json = json!({
            "time": sample_json(time, time.map(|s| s.seconds).into()),
            "wme_changes": sample_json(changes, changes.map(|s| s.wme_changes).into()),
            "firings": sample_json(firings, firings.map(|s| s.firings).into()),
        });
        self.reply_data(json, text);
    }

    fn stats_cycles(&mut self, csv: bool, sort: i32) {
        if !self.tracking_cycles && self.cycles.is_empty() {
            self.reply("Per-cycle statistics are not being tracked; `stats --track` starts recording them.\n");
            return;
        }
        let mut cycles = self.cycles.clone();
        let key = |sample: &CycleSample| match sort.abs() {
            2 => sample.seconds,
            3 => sample.wme_changes as f64,
            4 => sample.firings as f64,
            _ => sample.cycle as f64,
        };
        cycles.sort_by(|a, b| key(a).total_cmp(&key(b)));
        if sort < 0 {
            cycles.reverse();
        }
        let mut text = String::new();
        if csv {
            text.push_str("dc,time,wm_changes,firing_count,wm_size\n");
            for sample in &cycles {
                text.push_str(&format!(
                    "{},{:.6},{},{},{}\n",
                    sample.cycle,
                    sample.seconds,
                    sample.wme_changes,
                    sample.firings,
                    sample.wm_size
                ));
            }
        } else {
            text.push_str("    dc       time  wm changes    firings    wm size\n");
            for sample in &cycles {
                text.push_str(&format!(
                    "{:>6} {:>10.6} {:>11} {:>10} {:>10}\n",
                    sample.cycle,
                    sample.seconds,
                    sample.wme_changes,
                    sample.firings,
                    sample.wm_size
                ));
            }
        }
        let json = json!({
            "cycles": self.cycles.iter().map(|s| json!({
                "dc": s.cycle, "time": s.seconds, "wm_changes": s.wme_changes,
                "firings": s.firings, "wm_size": s.wm_size,
            })).collect::<Vec<_>>(),
        });
        self.reply_data(json, text);
    }
}
