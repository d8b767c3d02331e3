//! `elbow-effort healthcheck`: a plain HTTP/1.1 GET over a TCP socket, so the container image
//! needs neither a shell nor curl. Ok when the status is 200; every failure exits 1 (Docker
//! reserves exit code 2 of a health check).
//!
//! Depends on: nothing in the crate (std only).

use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Why the service is not healthy, or could not be asked.
#[derive(Debug, thiserror::Error)]
pub enum HealthcheckError {
    #[error("only http:// URLs are probed, got {0}")]
    NotHttp(String),
    #[error("cannot resolve {authority}: {source}")]
    Resolve {
        authority: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{0} resolves to no address")]
    NoAddress(String),
    #[error("cannot connect to {authority}: {source}")]
    Connect {
        authority: String,
        #[source]
        source: std::io::Error,
    },
    #[error("no answer from {url}: {source}")]
    NoAnswer {
        url: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{url} answered {status_line}")]
    Unhealthy { url: String, status_line: String },
    /// Setting up or writing to the connection failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// GETs `url` within `timeout`; Ok when it answers 200.
pub fn probe(url: &str, timeout: Duration) -> Result<(), HealthcheckError> {
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| HealthcheckError::NotHttp(url.to_string()))?;
    let (authority, path) = match rest.find('/') {
        Some(i) => (&rest[..i], &rest[i..]),
        None => (rest, "/"),
    };
    let address = authority
        .to_socket_addrs()
        .map_err(|source| HealthcheckError::Resolve {
            authority: authority.to_string(),
            source,
        })?
        .next()
        .ok_or_else(|| HealthcheckError::NoAddress(authority.to_string()))?;
    let mut stream = TcpStream::connect_timeout(&address, timeout).map_err(|source| {
        HealthcheckError::Connect {
            authority: authority.to_string(),
            source,
        }
    })?;
    stream.set_read_timeout(Some(timeout))?;
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {authority}\r\nConnection: close\r\n\r\n"
    )?;
    let mut head = [0u8; 64];
    let n = stream
        .read(&mut head)
        .map_err(|source| HealthcheckError::NoAnswer {
            url: url.to_string(),
            source,
        })?;
    let status_line = String::from_utf8_lossy(&head[..n]);
    let status = status_line.split_whitespace().nth(1).unwrap_or("");
    if status == "200" {
        Ok(())
    } else {
        Err(HealthcheckError::Unhealthy {
            url: url.to_string(),
            status_line: status_line.lines().next().unwrap_or("nothing").to_string(),
        })
    }
}
