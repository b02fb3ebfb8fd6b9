//! The zenoh security examples in deploy/zenoh, loaded as shipped: a router with mutual TLS
//! admits clients holding a certificate of its CA and refuses the others, and the
//! access-control rules let only the edge publish velocity commands while the driver's
//! frames and the viewers' subscriptions go through. Certificates come from
//! deploy/zenoh/make-test-certs.sh (needs the openssl CLI; the tests skip without it).

use lac_shared::{ZenohMode, ZenohSettings};
use lac_tests::free_port;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;
use tokio::sync::mpsc;

/// Waits for anything in these tests; generous, since a slow machine is not a failure.
const WAIT: Duration = Duration::from_secs(60);

fn deploy_zenoh() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../deploy/zenoh")
}

fn openssl_available() -> bool {
    Command::new("openssl").arg("version").output().is_ok_and(|o| o.status.success())
}

/// A CA and certificates for `names` in `dir`, from the example script.
fn make_certs(dir: &Path, names: &[&str]) {
    let status = Command::new("bash")
        .arg(deploy_zenoh().join("make-test-certs.sh"))
        .arg(dir)
        .args(names)
        .status()
        .expect("cannot run make-test-certs.sh");
    assert!(status.success(), "make-test-certs.sh failed");
}

#[derive(Deserialize)]
struct ConfigFile {
    zenoh: ZenohSettings,
}

/// The `[zenoh]` table of an example file, with certificate paths pointing into `certs`
/// and each `renames` pair (e.g. the role's certificate name) applied to the text.
fn example_settings(file: &str, certs: &Path, renames: &[(&str, &str)]) -> ZenohSettings {
    let path = deploy_zenoh().join(file);
    let mut text = std::fs::read_to_string(&path).expect("example file");
    text = text.replace("/etc/lac/tls/", &format!("{}/", certs.display()));
    for (from, to) in renames {
        text = text.replace(from, to);
    }
    toml::from_str::<ConfigFile>(&text).unwrap_or_else(|e| panic!("{file}: {e}")).zenoh
}

/// The cloud's example router settings listening on `port`, optionally without ACL.
fn router_settings(certs: &Path, port: u16, with_acl: bool) -> ZenohSettings {
    let mut settings = example_settings("cloud-secure.example.toml", certs, &[]);
    settings.listen = vec![format!("tls/127.0.0.1:{port}")];
    if !with_acl {
        settings.extra.remove("access_control");
    }
    settings
}

/// The edge's example settings as a client of the router on `port`, presenting the
/// certificate `cert_name` (`None`: no certificate at all).
fn client_settings(certs: &Path, port: u16, cert_name: Option<&str>) -> ZenohSettings {
    let renames = cert_name.map(|name| vec![("lac-edge.", format!("{name}."))]).unwrap_or_default();
    let renames: Vec<(&str, &str)> = renames.iter().map(|(a, b)| (*a, b.as_str())).collect();
    let mut settings = example_settings("edge-secure.example.toml", certs, &renames);
    settings.mode = ZenohMode::Client;
    settings.listen.clear();
    settings.connect = vec![format!("tls/127.0.0.1:{port}")];
    if cert_name.is_none() {
        settings.extra.remove("transport/link/tls/connect_private_key");
        settings.extra.remove("transport/link/tls/connect_certificate");
        settings.extra.remove("transport/link/tls/enable_mtls");
    }
    settings
}

async fn open(settings: &ZenohSettings) -> zenoh::Result<zenoh::Session> {
    let config = settings.to_config().expect("example settings are a valid zenoh config");
    match tokio::time::timeout(WAIT, zenoh::open(config)).await {
        Ok(result) => result,
        Err(_) => Err("session did not open".into()),
    }
}

/// Every sample under `lac/**` the session sees, as (key, payload text).
async fn collect(session: &zenoh::Session) -> mpsc::UnboundedReceiver<(String, String)> {
    let (tx, rx) = mpsc::unbounded_channel();
    session
        .declare_subscriber("lac/**")
        .callback(move |sample| {
            let payload = String::from_utf8_lossy(&sample.payload().to_bytes()).into_owned();
            let _ = tx.send((sample.key_expr().to_string(), payload));
        })
        .background()
        .await
        .unwrap();
    rx
}

/// Puts `before` (if any) then `key`/`payload` every 200 ms until `seen` receives that
/// sample; returns everything received up to and including it.
async fn put_until_seen(
    session: &zenoh::Session,
    before: Option<(&str, &str)>,
    key: &str,
    payload: &str,
    seen: &mut mpsc::UnboundedReceiver<(String, String)>,
) -> Vec<(String, String)> {
    let mut received = Vec::new();
    let deadline = tokio::time::Instant::now() + WAIT;
    loop {
        if let Some((k, p)) = before {
            session.put(k, p).await.unwrap();
        }
        session.put(key, payload).await.unwrap();
        let round = tokio::time::Instant::now() + Duration::from_millis(200);
        while let Ok(Some(sample)) = tokio::time::timeout_at(round, seen.recv()).await {
            let done = sample.0 == key && sample.1 == payload;
            received.push(sample);
            if done {
                return received;
            }
        }
        assert!(tokio::time::Instant::now() < deadline, "{key} = {payload} never arrived");
    }
}

#[test]
fn the_lac_toml_examples_equal_the_zenoh_json5_examples() {
    let certs = Path::new("/etc/lac/tls");
    let from_toml = router_settings(certs, 7447, true).to_config().unwrap();
    let tls = zenoh::Config::from_file(deploy_zenoh().join("tls-mtls.example.json5")).unwrap();
    let acl = zenoh::Config::from_file(deploy_zenoh().join("acl.example.json5")).unwrap();
    assert_eq!(
        from_toml.get_json("transport/link/tls").unwrap(),
        tls.get_json("transport/link/tls").unwrap()
    );
    assert_eq!(from_toml.get_json("mode").unwrap(), tls.get_json("mode").unwrap());
    assert_eq!(
        from_toml.get_json("access_control").unwrap(),
        acl.get_json("access_control").unwrap()
    );
    assert!(acl.get_json("access_control/enabled").unwrap().contains("true"));
    // The edge sends its certificate only with mTLS enabled on its side too.
    let edge = client_settings(certs, 7447, Some("lac-edge")).to_config().unwrap();
    for key in ["root_ca_certificate", "enable_mtls", "verify_name_on_connect"] {
        let key = format!("transport/link/tls/{key}");
        assert_eq!(edge.get_json(&key).unwrap(), tls.get_json(&key).unwrap(), "{key}");
    }
    let zenohd = zenoh::Config::from_file(deploy_zenoh().join("../zenohd.json5")).unwrap();
    assert_eq!(zenohd.get_json("mode").unwrap(), "\"router\"");
}

#[tokio::test(flavor = "multi_thread")]
async fn mutual_tls_admits_only_certificates_of_the_ca() {
    if !openssl_available() {
        eprintln!("skipped: no openssl CLI to make test certificates");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let certs = dir.path().join("lac");
    let foreign = dir.path().join("foreign");
    make_certs(&certs, &["lac-cloud", "lac-edge"]);
    make_certs(&foreign, &["lac-edge"]);
    let port = free_port();
    let router = open(&router_settings(&certs, port, false)).await.expect("router opens");
    let mut seen = collect(&router).await;

    let edge = open(&client_settings(&certs, port, Some("lac-edge"))).await.expect("edge connects");
    put_until_seen(&edge, None, "lac/robot/go1/status", "over tls", &mut seen).await;

    let without_cert = open(&client_settings(&certs, port, None)).await;
    assert!(without_cert.is_err(), "a client without a certificate connected");

    let mut other_ca = client_settings(&certs, port, Some("lac-edge"));
    let foreign_dir = foreign.display().to_string();
    for key in ["connect_private_key", "connect_certificate"] {
        let file = if key.ends_with("key") { "lac-edge.key" } else { "lac-edge.pem" };
        other_ca
            .extra
            .insert(format!("transport/link/tls/{key}"), format!("\"{foreign_dir}/{file}\""));
    }
    let other = open(&other_ca).await;
    assert!(other.is_err(), "a client with a certificate of another CA connected");

    // The admitted client is still served after the refused ones.
    put_until_seen(&edge, None, "lac/robot/go1/status", "still here", &mut seen).await;
    edge.close().await.unwrap();
    router.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread")]
async fn access_control_lets_only_the_edge_command_the_robot() {
    if !openssl_available() {
        eprintln!("skipped: no openssl CLI to make test certificates");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let certs = dir.path().to_path_buf();
    make_certs(&certs, &["lac-cloud", "lac-edge", "lac-driver", "lac-viewer"]);
    let port = free_port();
    let router = open(&router_settings(&certs, port, true)).await.expect("router opens");
    let mut at_router = collect(&router).await;

    let viewer = open(&client_settings(&certs, port, Some("lac-viewer"))).await.expect("viewer");
    let mut at_viewer = collect(&viewer).await;
    let driver = open(&client_settings(&certs, port, Some("lac-driver"))).await.expect("driver");
    let edge = open(&client_settings(&certs, port, Some("lac-edge"))).await.expect("edge");

    // The driver's frames pass; its velocity commands, sent first each time on the same
    // link, never do.
    let received = put_until_seen(
        &driver,
        Some(("lac/robot/go1/cmd_vel", "from driver")),
        "lac/robot/go1/rgbd",
        "frame",
        &mut at_router,
    )
    .await;
    assert!(
        !received.iter().any(|(_, payload)| payload == "from driver"),
        "the driver's cmd_vel reached the router: {received:?}"
    );

    // The edge's commands pass and are delivered to the router and to the viewer.
    put_until_seen(&edge, None, "lac/robot/go1/cmd_vel", "from edge", &mut at_router).await;
    let at_viewer_received =
        put_until_seen(&edge, None, "lac/robot/go1/cmd_vel", "from edge", &mut at_viewer).await;
    assert!(!at_viewer_received.iter().any(|(_, payload)| payload == "from driver"));

    // Everything the router saw up to a last driver frame: no command but the edge's.
    let rest =
        put_until_seen(&driver, None, "lac/robot/go1/rgbd", "last frame", &mut at_router).await;
    for (key, payload) in &rest {
        if key.ends_with("/cmd_vel") {
            assert_eq!(payload, "from edge", "a cmd_vel not from the edge reached the router");
        }
    }

    for session in [edge, driver, viewer, router] {
        session.close().await.unwrap();
    }
}
