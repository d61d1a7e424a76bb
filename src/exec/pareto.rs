//! The pareto job: units are NSGA-II generations, each needing the one before (so they are not
//! pipelined; the candidates of a generation, and each candidate's occupants, run in parallel
//! inside it); the whole search state is the checkpoint, there is no stream.

use super::ExecError;
use super::engine::{Finished, Job, NoStream};
use crate::output;
use crate::study::Study;
use crate::study::pareto::{self, ParetoSpec, ParetoState};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A pareto study as a job.
pub struct ParetoJob<'a> {
    study: &'a Study,
    spec: &'a ParetoSpec,
    dir: PathBuf,
}

impl<'a> ParetoJob<'a> {
    pub fn new(study: &'a Study, spec: &'a ParetoSpec, dir: &Path) -> Self {
        ParetoJob {
            study,
            spec,
            dir: dir.to_owned(),
        }
    }
}

impl Job for ParetoJob<'_> {
    type State = ParetoState;
    type Evaluated = ();
    type Stream = NoStream;
    const PIPELINED: bool = false;

    fn unit_label(&self) -> &'static str {
        "generations"
    }

    fn units(&self) -> u64 {
        self.spec.generations as u64
    }

    fn weight(&self, _unit: u64) -> u64 {
        1
    }

    fn fresh(&self, _first_unit: u64) -> Result<ParetoState, ExecError> {
        Ok(pareto::start(self.study, self.spec)?)
    }

    fn open_stream(&self, _resumed: Option<&ParetoState>) -> Result<Option<NoStream>, ExecError> {
        Ok(None)
    }

    /// A generation's work needs the state: it is done in [`Job::fold`].
    fn evaluate(&self, _unit: u64) -> Result<(), ExecError> {
        Ok(())
    }

    fn fold(&self, state: &mut ParetoState, _unit: u64, _: ()) -> Result<Option<std::convert::Infallible>, ExecError> {
        pareto::step(self.study, self.spec, state)?;
        Ok(None)
    }

    fn finish(
        &self,
        state: ParetoState,
        _: Option<NoStream>,
        _: Range<u64>,
        _: &(dyn Fn(u64) + Sync),
    ) -> Result<Finished, ExecError> {
        let (front, archive) = output::pareto::members(self.study, self.spec, &state);
        let written = output::pareto::write(self.study, self.spec, &state, &front, &archive, &self.dir)?;
        Ok(Finished {
            written,
            summary: output::pareto::summary_text(self.spec, &state, &front),
            ..Finished::default()
        })
    }
}
