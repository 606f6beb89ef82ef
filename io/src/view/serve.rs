//! Serving the page over HTTP on the loopback address: a minimal HTTP/1.1 responder that
//! answers `GET /` and `GET /view.html` with the page, one connection at a time, and closes
//! each connection after its answer.

use crate::error::IoError;
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::path::Path;
use std::time::Duration;

/// The longest request head read (bytes).
const MAX_HEAD: usize = 16 * 1024;

/// Serves the page at `page` on `127.0.0.1:port` (0: a free port) until the process is
/// ended; `ready` is told the address once it listens. Returns only if the page cannot be
/// read or the address cannot be bound; a failed connection is dropped and the next served.
pub fn serve(page: &Path, port: u16, ready: impl FnOnce(SocketAddr)) -> Result<(), IoError> {
    let body = std::fs::read(page).map_err(|e| IoError::file("reading", page, e))?;
    let address = format!("127.0.0.1:{port}");
    let listener = TcpListener::bind(&address).map_err(|source| IoError::Serve {
        address: address.clone(),
        source,
    })?;
    let local = listener.local_addr().map_err(|source| IoError::Serve {
        address: address.clone(),
        source,
    })?;
    ready(local);
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        let _ = answer(stream, &body);
    }
    Ok(())
}

// reads one request's head and answers it
fn answer(mut stream: TcpStream, page: &[u8]) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(10)))?;
    stream.set_write_timeout(Some(Duration::from_secs(60)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request = String::new();
    reader.read_line(&mut request)?;
    // the header lines, up to the blank line that ends them
    let mut read = request.len();
    loop {
        let mut line = String::new();
        let n = reader.read_line(&mut line)?;
        read += n;
        if n == 0 || line.trim_end().is_empty() || read > MAX_HEAD {
            break;
        }
    }
    let mut words = request.split_whitespace();
    let (method, target) = (words.next().unwrap_or(""), words.next().unwrap_or(""));
    let path = target.split(['?', '#']).next().unwrap_or("");
    let (status, kind, body): (&str, &str, &[u8]) = match (method, path) {
        ("GET" | "HEAD", "/" | "/view.html") => ("200 OK", "text/html; charset=utf-8", page),
        ("GET" | "HEAD", _) => ("404 Not Found", "text/plain", b"not found\n"),
        _ => (
            "405 Method Not Allowed",
            "text/plain",
            b"only GET and HEAD\n",
        ),
    };
    write!(
        stream,
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if method != "HEAD" {
        stream.write_all(body)?;
    }
    stream.flush()
}
