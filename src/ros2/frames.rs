//! The node's `/tf` and `/tf_static` subscriptions, with tf2's listener
//! QoS, feeding a [`TfBuffer`]. `/tf_static` is transient-local, so that
//! the static transforms published before rhcd started (a
//! `static_transform_publisher` sends its once) reach it when it joins;
//! `/tf` is volatile. Both are absolute names, as tf2's are, whatever the
//! node's namespace.

use super::msg::TFMessage;
use super::tf::{TfBuffer, TfRefused};
use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::{Context, MessageTypeName, Node, QosProfile, Subscription};

/// tf2's listeners keep the last 100 of each topic.
const TF_DEPTH: usize = 100;
/// Messages taken from each topic a tick at most: a flood waits in the
/// readers' bounded history (the oldest dropped) rather than holding the
/// link thread.
const TAKES_PER_TICK: usize = 16;

/// The subscriptions and the transforms they brought.
pub struct Frames {
    tf: Subscription<TFMessage>,
    tf_static: Subscription<TFMessage>,
    /// The newest transform of each pair.
    pub buffer: TfBuffer,
}

fn qos(durability: Durability) -> QosProfile {
    QosProfile::publisher_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(durability)
        .history(History::KeepLast { depth: TF_DEPTH })
}

impl Frames {
    /// Subscribes `node` to `/tf` and `/tf_static`; the error is RustDDS's,
    /// as text, with what was being made.
    pub fn open(context: &Context, node: &mut Node) -> Result<Self, (&'static str, String)> {
        let ty = || MessageTypeName::new("tf2_msgs", "TFMessage");
        let mut sub = |name: &'static str, durability| {
            let q = qos(durability);
            let topic = context
                .create_topic(format!("rt{name}"), ty(), &q)
                .map_err(|e| (name, format!("{e:?}")))?;
            node.create_subscription::<TFMessage>(&topic, Some(q))
                .map_err(|e| (name, format!("{e:?}")))
        };
        Ok(Self {
            tf: sub("/tf", Durability::Volatile)?,
            tf_static: sub("/tf_static", Durability::TransientLocal)?,
            buffer: TfBuffer::new(),
        })
    }

    /// Takes what has arrived into the buffer; `refused` hears each
    /// transform not kept (None: a message that does not decode).
    pub fn take(&mut self, mut refused: impl FnMut(Option<&TfRefused>)) {
        for sub in [&self.tf, &self.tf_static] {
            for _ in 0..TAKES_PER_TICK {
                match sub.take() {
                    Ok(None) => break,
                    Err(_) => refused(None),
                    Ok(Some((m, _))) => {
                        for t in &m.transforms {
                            if let Err(why) = self.buffer.insert(t) {
                                refused(Some(&why));
                            }
                        }
                    }
                }
            }
        }
    }
}
