//! A reload: the config file read again, its reloadable keys handed to the
//! threads they concern, anything else refusing the whole file.

use super::super::handoff::{Live, OptimizerCommand, ReferenceChange, ReporterCommand};
use super::super::notify;
use super::{Controls, QUEUE};
use crate::config::Reloadable;
use crate::service::{Command, Reply, reload};

impl Controls {
    /// Re-reads the config file: the reloadable keys it changed take effect
    /// at the next boundary; any other change refuses the whole file, and a
    /// file that does not load keeps the running config.
    pub fn reload(&self) -> Reply {
        notify::reloading();
        let reply = self.try_reload();
        match &reply.error {
            None => tracing::info!(
                changed = reply.changed.as_deref().unwrap_or_default().join(" "),
                "config reloaded"
            ),
            Some(e) => tracing::error!("{e}"),
        }
        notify::reloaded();
        reply
    }

    fn try_reload(&self) -> Reply {
        let mut running = self.running.lock();
        let Some(old_file) = &running.file else {
            return Reply::error("reload refused: no config file to read");
        };
        let (cfg, file) = match old_file.reload() {
            Ok(loaded) => loaded,
            Err(e) => {
                return Reply::error(format!("reload failed: {e}; the running config is kept"));
            }
        };
        let mut changed = match reload::check((&running.cfg, old_file), (&cfg, &file)) {
            Ok(changed) => changed,
            Err(refused) => return Reply::error(refused),
        };
        // The key file's path needs a restart; its bytes are read again.
        let new_key = match self.link_key.get().map(|k| k.read_again()).transpose() {
            Ok(key) => key.flatten(),
            Err(e) => {
                return Reply::error(format!("reload failed: {e}; the running config is kept"));
            }
        };
        if new_key.is_some() {
            changed.push("link.key_file".into());
            changed.sort();
        }
        // Every field, without `..`: a new reloadable value does not compile
        // until it is handed to the thread it concerns.
        let old = running.cfg.reloadable();
        let Reloadable {
            reference,
            summary_interval,
            log_level,
            faults,
            safety,
        } = cfg.reloadable();
        if safety.max_state < old.safety.max_state {
            let commanded = (reference == old.reference).then_some(&running.commanded[..]);
            if let Err(e) = self.envelope_holds(&safety, commanded.unwrap_or_default()) {
                return Reply::error(format!(
                    "reload refused: safety.max_state = {}: {e}; the running config is kept",
                    safety.max_state
                ));
            }
        }
        let to_optimizer =
            usize::from(reference != old.reference) + usize::from(faults != old.faults);
        if self.optimizer.len() + to_optimizer > QUEUE {
            return Reply::error(format!(
                "reload refused: busy: {QUEUE} changes already wait for the optimizer"
            ));
        }
        // Room checked above, and every sender holds `running`.
        if reference != old.reference {
            if let Err(e) = self.tried(&reference, &safety, &Command::Reload) {
                return Reply::error(format!("reload refused: {e}; the running config is kept"));
            }
            // Tried first: a refused one leaves everything as it was.
            let (trial, verdict) = self.trial(&safety);
            let change = ReferenceChange::Set(Box::new(reference), trial);
            let sent = self.to_optimizer(OptimizerCommand::Reference(change));
            let tried = Self::await_trial(&cfg, sent, verdict);
            if let Some(e) = tried.error {
                return Reply::error(format!("reload refused: {e}"));
            }
            running.commanded.clear();
        }
        if log_level != old.log_level
            && let Some(set) = &self.log_filter
            && let Err(e) = set(&log_level)
        {
            return Reply::error(format!("reload failed: report.log_level: {e}"));
        }
        if faults != old.faults {
            let _ = self.optimizer.try_send(OptimizerCommand::Faults(faults));
            self.plant.lock().write(faults);
        }
        if summary_interval != old.summary_interval {
            let _ = self
                .reporter
                .try_send(ReporterCommand::Interval(summary_interval));
        }
        if safety != old.safety || faults != old.faults {
            self.fast.lock().write(Live { safety, faults });
        }
        if let (Some(slot), Some(key)) = (self.link_key.get(), new_key) {
            slot.install(key);
        }
        running.cfg = cfg;
        running.file = Some(file);
        Reply {
            changed: Some(changed),
            ..Reply::done()
        }
    }
}
