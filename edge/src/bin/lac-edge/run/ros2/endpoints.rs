//! ROS 2 publishers and subscriptions on the edge's zenoh session, in the configured
//! convention. rmw_zenoh: typed data keys, the node's and every endpoint's liveliness
//! token, and the attachment (sequence number, source time stamp, GID) on each sample;
//! bridge: topic-name keys, raw CDR, nothing else. A latched publisher also answers
//! `get`s on its key with the last sample (for late joiners); under rmw_zenoh it is an
//! advanced publisher with a one-sample cache and publisher detection, as rmw_zenoh_cpp
//! (0.2.2 and later) declares transient-local publishers, so a late rmw_zenoh subscription's
//! history query gets the last sample.

use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::anyhow;
use lac_shared::ros2::rmw_zenoh::liveliness::gid_for;
use lac_shared::ros2::rmw_zenoh::{
    Attachment, EndpointKind, LivelinessToken, NodeIdentity, QosProfile, TopicIdentity,
};
use lac_shared::ros2::{Ros2Naming, RosMessage, dds_type_name, encode, type_hash};
use zenoh::Wait;
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;
use zenoh_ext::{AdvancedPublisherBuilderExt, CacheConfig};

/// The last sample of a latched publisher: payload and attachment.
type Latched = Arc<Mutex<Option<(Vec<u8>, Option<Vec<u8>>)>>>;

fn zerr(what: &'static str) -> impl Fn(zenoh::Error) -> anyhow::Error {
    move |e| anyhow!("{what}: {e}")
}

/// The ROS 2 node the edge appears as, and everything it declared.
pub struct Ros2Node {
    session: zenoh::Session,
    naming: Ros2Naming,
    /// `None` in the bridge convention (no tokens).
    identity: Option<NodeIdentity>,
    next_entity_id: u64,
    tokens: Vec<zenoh::liveliness::LivelinessToken>,
    queryables: Vec<zenoh::query::Queryable<()>>,
    subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
}

impl Ros2Node {
    /// Declares the node (its liveliness token under rmw_zenoh).
    pub async fn declare(
        session: zenoh::Session,
        naming: Ros2Naming,
        node_name: &str,
    ) -> anyhow::Result<Self> {
        let identity = naming.uses_rmw_metadata().then(|| NodeIdentity {
            domain_id: naming.domain_id,
            zid: session.zid().to_string(),
            node_id: 0,
            enclave: "/".into(),
            namespace: naming.namespace.clone(),
            name: node_name.to_owned(),
        });
        let mut node = Self {
            session,
            naming,
            identity,
            next_entity_id: 1,
            tokens: Vec::new(),
            queryables: Vec::new(),
            subscribers: Vec::new(),
        };
        if let Some(identity) = &node.identity {
            let key = LivelinessToken::node(identity.clone()).to_keyexpr()?;
            node.declare_token(key).await?;
        }
        Ok(node)
    }

    async fn declare_token(&mut self, key: String) -> anyhow::Result<()> {
        let token = self
            .session
            .liveliness()
            .declare_token(key)
            .await
            .map_err(zerr("cannot declare a ROS 2 liveliness token"))?;
        self.tokens.push(token);
        Ok(())
    }

    /// Declares the endpoint's token (rmw_zenoh); its GID.
    async fn announce<T: RosMessage>(
        &mut self,
        topic: &str,
        kind: EndpointKind,
        qos: QosProfile,
    ) -> anyhow::Result<Option<[u8; 16]>> {
        let Some(identity) = self.identity.clone() else { return Ok(None) };
        let entity_id = self.next_entity_id;
        self.next_entity_id += 1;
        let topic = TopicIdentity {
            topic: self.naming.qualified_topic(topic)?,
            dds_type: dds_type_name(T::TYPE_NAME)?,
            type_hash: type_hash(T::TYPE_NAME)?,
            qos,
        };
        let key = LivelinessToken::endpoint(identity, entity_id, kind, topic).to_keyexpr()?;
        let gid = gid_for(&key);
        self.declare_token(key).await?;
        Ok(Some(gid))
    }

    /// A publisher of `T` on `topic`; `latched` keeps the last sample for `get`s (and
    /// announces transient-local durability).
    pub async fn publisher<T: RosMessage>(
        &mut self,
        topic: &str,
        latched: bool,
    ) -> anyhow::Result<RosPublisher<T>> {
        let key = self.naming.data_key::<T>(topic)?;
        let qos = if latched { QosProfile::transient_local(1) } else { QosProfile::keep_last(10) };
        let gid = self.announce::<T>(topic, EndpointKind::Publisher, qos).await?;
        let builder =
            self.session.declare_publisher(key.clone()).congestion_control(CongestionControl::Drop);
        let publisher = if latched && self.naming.uses_rmw_metadata() {
            let advanced = builder
                .cache(CacheConfig::default().max_samples(1))
                .publisher_detection()
                .await
                .map_err(zerr("cannot declare a transient-local ROS 2 publisher"))?;
            DataPublisher::Cached(advanced)
        } else {
            DataPublisher::Plain(builder.await.map_err(zerr("cannot declare a ROS 2 publisher"))?)
        };
        let latest: Option<Latched> = latched.then(Latched::default);
        if let Some(latest) = &latest {
            let (latest, reply_key) = (latest.clone(), key.clone());
            let queryable = self
                .session
                .declare_queryable(key.clone())
                .callback(move |query| {
                    let last = latest.lock().ok().and_then(|slot| slot.clone());
                    if let Some((payload, attachment)) = last {
                        let reply = query.reply(reply_key.clone(), payload).attachment(attachment);
                        if let Err(e) = reply.wait() {
                            tracing::debug!(error = %e, "cannot answer a late joiner");
                        }
                    }
                })
                .await
                .map_err(zerr("cannot declare the latched sample's queryable"))?;
            self.queryables.push(queryable);
        }
        Ok(RosPublisher {
            topic: topic.to_owned(),
            publisher,
            gid,
            sequence: AtomicI64::new(0),
            latest,
            _type: std::marker::PhantomData,
        })
    }

    /// A subscription to `T` on `topic`; `on_sample` gets each sample's CDR bytes.
    pub async fn subscribe<T: RosMessage>(
        &mut self,
        topic: &str,
        on_sample: impl Fn(&[u8]) + Send + Sync + 'static,
    ) -> anyhow::Result<String> {
        let key = self.naming.data_key::<T>(topic)?;
        self.announce::<T>(topic, EndpointKind::Subscription, QosProfile::keep_last(10)).await?;
        let subscriber = self
            .session
            .declare_subscriber(key.clone())
            .callback(move |sample: Sample| on_sample(&sample.payload().to_bytes()))
            .await
            .map_err(zerr("cannot declare a ROS 2 subscription"))?;
        self.subscribers.push(subscriber);
        Ok(key)
    }

    /// Undeclares subscriptions, queryables and tokens.
    pub async fn close(self) {
        for subscriber in self.subscribers {
            let _ = subscriber.undeclare().await;
        }
        for queryable in self.queryables {
            let _ = queryable.undeclare().await;
        }
        for token in self.tokens {
            let _ = token.undeclare().await;
        }
    }
}

/// The zenoh publisher under a ROS 2 one: plain, or with the history cache late
/// rmw_zenoh subscriptions query.
enum DataPublisher {
    Plain(zenoh::pubsub::Publisher<'static>),
    Cached(zenoh_ext::AdvancedPublisher<'static>),
}

/// A typed ROS 2 publisher.
pub struct RosPublisher<T> {
    topic: String,
    publisher: DataPublisher,
    /// rmw_zenoh only: the GID the attachment carries.
    gid: Option<[u8; 16]>,
    sequence: AtomicI64,
    latest: Option<Latched>,
    _type: std::marker::PhantomData<fn(T)>,
}

impl<T: RosMessage> RosPublisher<T> {
    /// Encodes and puts `msg` (with rmw_zenoh's attachment when the convention has one).
    pub fn put(&self, msg: &T) -> anyhow::Result<()> {
        let payload = encode(msg)?;
        let attachment = self.gid.map(|source_gid| {
            let sequence_number = self.sequence.fetch_add(1, Ordering::Relaxed) + 1;
            let source_timestamp = SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0, |d| i64::try_from(d.as_nanos()).unwrap_or(i64::MAX));
            Attachment { sequence_number, source_timestamp, source_gid }.encode().to_vec()
        });
        if let Some(latest) = &self.latest
            && let Ok(mut slot) = latest.lock()
        {
            *slot = Some((payload.clone(), attachment.clone()));
        }
        let sent = match &self.publisher {
            DataPublisher::Plain(p) => p.put(payload).attachment(attachment).wait(),
            DataPublisher::Cached(p) => p.put(payload).attachment(attachment).wait(),
        };
        sent.map_err(|e| anyhow!("cannot publish on {}: {e}", self.topic))
    }

    pub fn undeclare(self) {
        let _ = match self.publisher {
            DataPublisher::Plain(p) => p.undeclare().wait(),
            DataPublisher::Cached(p) => p.undeclare().wait(),
        };
    }
}
