//! Loopback ports and zenoh settings on them (multicast scouting off, explicit tcp
//! endpoints on 127.0.0.1), as every cross-process test uses.

use lac_shared::ZenohSettings;

/// A TCP port that was free a moment ago on 127.0.0.1.
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("the loopback interface has a free port")
}

/// `tcp/127.0.0.1:{port}`.
pub fn tcp_endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// A zenoh peer listening on `listen` (if any) and connecting to `connect`.
pub fn loopback_peer(listen: Option<u16>, connect: &[u16]) -> ZenohSettings {
    let listen: Vec<String> = listen.into_iter().map(tcp_endpoint).collect();
    let connect: Vec<String> = connect.iter().copied().map(tcp_endpoint).collect();
    let listen: Vec<&str> = listen.iter().map(String::as_str).collect();
    let connect: Vec<&str> = connect.iter().map(String::as_str).collect();
    ZenohSettings::peer(&listen, &connect)
}

/// A zenoh client of the router or peer at `port`.
pub fn loopback_client(port: u16) -> ZenohSettings {
    ZenohSettings::client(&[&tcp_endpoint(port)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_name_only_loopback_endpoints() {
        let s = loopback_peer(Some(7000), &[7001, 7002]);
        assert_eq!(s.listen, vec!["tcp/127.0.0.1:7000"]);
        assert_eq!(s.connect, vec!["tcp/127.0.0.1:7001", "tcp/127.0.0.1:7002"]);
        assert!(!s.multicast_scouting);
        assert_eq!(loopback_client(9).connect, vec!["tcp/127.0.0.1:9"]);
        assert_ne!(free_port(), 0);
    }
}
