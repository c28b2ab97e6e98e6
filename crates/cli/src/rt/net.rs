//! Precise receive timing. A socket read timeout (`SO_RCVTIMEO`) is rounded up to the kernel tick
//! (4 ms at 250 Hz), far too coarse for a 30 ms loop; so a receiver thread blocks on the socket,
//! stamps each datagram with its arrival instant, and hands it over a channel, whose timed wait
//! uses the high-resolution futex timeout.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// A received datagram with its arrival instant.
#[derive(Debug, Clone)]
pub struct Packet {
    /// The bytes.
    pub bytes: Vec<u8>,
    /// Sender.
    pub from: SocketAddr,
    /// Arrival instant (taken right after the read returned).
    pub at: Instant,
}

/// Outcome of a timed wait.
#[derive(Debug)]
pub enum Wait {
    /// A datagram arrived.
    Packet(Packet),
    /// The deadline passed.
    Timeout,
    /// The receiver thread stopped on a socket error.
    Failed(std::io::Error),
}

/// The receiver thread and its channel; stopped and joined on drop.
#[derive(Debug)]
pub struct Inbox {
    rx: mpsc::Receiver<std::io::Result<Packet>>,
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl Inbox {
    /// Starts receiving on a clone of `socket`.
    ///
    /// # Errors
    /// The socket cannot be cloned or configured.
    pub fn spawn(socket: &UdpSocket) -> std::io::Result<Self> {
        let s = socket.try_clone()?;
        // Only bounds how long the thread takes to notice `stop`; arrival stamps are unaffected.
        s.set_read_timeout(Some(Duration::from_millis(50)))?;
        let stop = Arc::new(AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        let flag = Arc::clone(&stop);
        let handle = std::thread::spawn(move || {
            let mut buf = vec![0u8; 65_536];
            while !flag.load(Ordering::Relaxed) {
                match s.recv_from(&mut buf) {
                    Ok((n, from)) => {
                        let p = Packet { bytes: buf[..n].to_vec(), from, at: Instant::now() };
                        if tx.send(Ok(p)).is_err() {
                            return;
                        }
                    }
                    Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
                    // ICMP "port unreachable" from an earlier send surfaces here on Linux; the
                    // peer may simply not be up yet, so it is not fatal.
                    Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => {}
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        return;
                    }
                }
            }
        });
        Ok(Self { rx, stop, handle: Some(handle) })
    }

    /// Waits for the next datagram until `deadline`.
    pub fn wait_until(&self, deadline: Instant) -> Wait {
        let timeout = deadline.saturating_duration_since(Instant::now());
        match self.rx.recv_timeout(timeout) {
            Ok(Ok(p)) => Wait::Packet(p),
            Ok(Err(e)) => Wait::Failed(e),
            Err(mpsc::RecvTimeoutError::Timeout) => Wait::Timeout,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                Wait::Failed(std::io::Error::other("the receiver thread stopped"))
            }
        }
    }
}

impl Drop for Inbox {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}
