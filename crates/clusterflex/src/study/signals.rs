//! The metrics of the study's runs' outputs, each computed once however many comparisons read it: a run
//! is the baseline or the variant of up to five of the paper's figures (multi-beam rigid: Figs. 5, 5b,
//! 6b, 8 and 12), each reading the same outputs' maximum, minimum, dominant frequency and vibration band.

use crate::simulate::SimulationRun;
use clusterflex_report::metrics::{
    signal_metrics, vibration_band, SignalMetrics, VibrationMetrics,
};
use std::borrow::Cow;
use std::sync::{Mutex, OnceLock};

/// One set of runs (one per variant, [`super::VARIANTS`] order) and the metrics of their outputs,
/// computed on first use from any thread.
pub(super) struct RunSignals<'a> {
    runs: Vec<&'a SimulationRun>,
    /// Per run, per channel (and last, the zero signal of an output the run lacks): the whole record's
    /// metrics (`None`: the signal has none).
    whole: Vec<Vec<OnceLock<Option<SignalMetrics>>>>,
    /// Per run, per channel: the vibration band at each cut-off asked for so far.
    bands: Vec<Vec<Mutex<BandsByCutoff>>>,
}

/// An output's vibration-band metrics by cut-off (Hz), `None` where the signal has none.
type BandsByCutoff = Vec<(f64, Option<VibrationMetrics>)>;

impl<'a> RunSignals<'a> {
    /// No metrics computed yet.
    pub(super) fn new(runs: Vec<&'a SimulationRun>) -> Self {
        let per_channel = |run: &SimulationRun| run.response.channels.len() + 1;
        RunSignals {
            whole: runs
                .iter()
                .map(|r| (0..per_channel(r)).map(|_| OnceLock::new()).collect())
                .collect(),
            bands: runs
                .iter()
                .map(|r| {
                    (0..per_channel(r))
                        .map(|_| Mutex::new(Vec::new()))
                        .collect()
                })
                .collect(),
            runs,
        }
    }

    /// The runs, [`super::VARIANTS`] order.
    pub(super) fn runs(&self) -> &[&'a SimulationRun] {
        &self.runs
    }

    /// The index of output `name` among run `k`'s channels; the channel count where the run has no such
    /// output.
    fn channel_index(&self, k: usize, name: &str) -> usize {
        let channels = &self.runs[k].response.channels;
        channels
            .iter()
            .position(|c| c.name == name)
            .unwrap_or(channels.len())
    }

    /// Run `k`'s samples of output `name`, or zeros where the variant has no such output (a rigid
    /// connection does not deflect).
    fn values(&self, k: usize, name: &str) -> Cow<'a, [f64]> {
        super::channel_values(self.runs[k], name).1
    }

    /// [`signal_metrics`] of run `k`'s output `name` (of [`RunSignals::values`]).
    pub(super) fn metrics(&self, k: usize, name: &str) -> Option<SignalMetrics> {
        *self.whole[k][self.channel_index(k, name)]
            .get_or_init(|| signal_metrics(&self.runs[k].response.t, &self.values(k, name)).ok())
    }

    /// [`vibration_band`] of run `k`'s output `name` above `cutoff_hz`.
    pub(super) fn band(&self, k: usize, name: &str, cutoff_hz: f64) -> Option<VibrationMetrics> {
        let mut known = self.bands[k][self.channel_index(k, name)]
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(&(_, band)) = known
            .iter()
            .find(|(c, _)| c.to_bits() == cutoff_hz.to_bits())
        {
            return band;
        }
        let band = vibration_band(&self.runs[k].response.t, &self.values(k, name), cutoff_hz).ok();
        known.push((cutoff_hz, band));
        band
    }
}
