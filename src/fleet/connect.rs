//! The server's address, the password and TLS.
//!
//! The address is a libpq URL (`postgresql://user@host:port/database?sslmode=…`) from the
//! argument or `LOOKOUT_LIBRARY_URL`. A password is taken only from `PGPASSWORD` or the password
//! file (`PGPASSFILE`, else `~/.pgpass`, in libpq's format and with its rule that the file must
//! not be readable by others): a URL with a password in it is refused, because URLs end up in
//! shell histories, view files, recordings and logs. TLS follows `sslmode` (default `prefer`:
//! TLS whenever the server offers it; `require`: never without); the server's certificate is
//! checked against `PGSSLROOTCERT` (else `~/.postgresql/root.crt`) when there is one, else
//! against the system's certificate authorities.

use super::FleetError;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Duration;

/// Where the URL comes from when no argument gives it.
pub const URL_ENV: &str = "LOOKOUT_LIBRARY_URL";

/// Whether `s` names a server rather than a voyage database file.
pub fn is_server_url(s: &str) -> bool {
    s.starts_with("postgresql://") || s.starts_with("postgres://")
}

/// The URL of the argument, else of `LOOKOUT_LIBRARY_URL`.
pub fn resolve_url(arg: Option<&str>) -> Result<String, FleetError> {
    match arg.map(str::to_owned).or_else(|| std::env::var(URL_ENV).ok().filter(|u| !u.is_empty())) {
        Some(u) => Ok(u),
        None => Err(FleetError::Said(format!(
            "no fleet library named: give its URL (postgresql://user@host/database) or set {URL_ENV}"
        ))),
    }
}

/// A server to connect to, with its password found and TLS chosen.
#[derive(Clone)]
pub struct Server {
    config: postgres::Config,
    /// `user@host:port/database`, for messages (never a password).
    pub at: String,
}

impl std::fmt::Debug for Server {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Server({})", self.at)
    }
}

impl Server {
    /// Parses the URL and finds the password (the environment, then the password file).
    pub fn parse(url: &str) -> Result<Server, FleetError> {
        if !is_server_url(url) {
            return Err(FleetError::Said(format!("{url}: expected a URL beginning postgresql://")));
        }
        let mut config = postgres::Config::from_str(url).map_err(|e| FleetError::Said(format!("{}: {e}", redact(url))))?;
        if config.get_password().is_some() {
            return Err(FleetError::Said(format!(
                "{}: the URL holds a password; put it in PGPASSWORD or ~/.pgpass instead (URLs end up in shell histories, files and logs)",
                redact(url)
            )));
        }
        if config.get_user().is_none() {
            let user = std::env::var("PGUSER").or_else(|_| std::env::var("USER")).unwrap_or_else(|_| "postgres".into());
            config.user(&user);
        }
        let host = match config.get_hosts().first() {
            Some(postgres::config::Host::Tcp(h)) => h.clone(),
            #[cfg(unix)]
            Some(postgres::config::Host::Unix(p)) => p.display().to_string(),
            None => "localhost".into(),
        };
        let port = config.get_ports().first().copied().unwrap_or(5432);
        let user = config.get_user().unwrap_or_default().to_owned();
        let db = config.get_dbname().unwrap_or(&user).to_owned();
        if let Some(pw) = std::env::var("PGPASSWORD")
            .ok()
            .filter(|p| !p.is_empty())
            .or_else(|| password_from_file(&host, port, &db, &user))
        {
            config.password(pw);
        }
        config.connect_timeout(Duration::from_secs(10));
        // a server that goes silent (a link down) is given up within about a minute
        config.keepalives_idle(Duration::from_secs(30));
        config.keepalives_interval(Duration::from_secs(10));
        config.keepalives_retries(3);
        #[cfg(target_os = "linux")]
        config.tcp_user_timeout(Duration::from_secs(60));
        config.application_name("lookout");
        Ok(Server {
            config,
            at: format!("{user}@{host}:{port}/{db}"),
        })
    }

    /// A new connection.
    pub fn connect(&self) -> Result<postgres::Client, FleetError> {
        let tls = tls_connector().map_err(|why| FleetError::Said(format!("{}: TLS: {why}", self.at)))?;
        self.config.connect(tls).map_err(|cause| FleetError::Sql {
            at: self.at.clone(),
            what: "cannot connect".into(),
            cause,
        })
    }
}

/// The URL without a password, for messages.
fn redact(url: &str) -> String {
    match (url.find("://"), url.rfind('@')) {
        (Some(s), Some(at)) if at > s => {
            let creds = &url[s + 3..at];
            match creds.split_once(':') {
                Some((user, _)) => format!("{}{user}:***{}", &url[..s + 3], &url[at..]),
                None => url.to_owned(),
            }
        }
        _ => url.to_owned(),
    }
}

fn tls_connector() -> Result<tokio_postgres_rustls::MakeRustlsConnect, String> {
    let mut roots = rustls::RootCertStore::empty();
    match root_cert_file() {
        Some(file) => {
            use rustls::pki_types::pem::PemObject;
            let certs = rustls::pki_types::CertificateDer::pem_file_iter(&file).map_err(|e| format!("{}: {e}", file.display()))?;
            for c in certs {
                let c = c.map_err(|e| format!("{}: {e}", file.display()))?;
                roots.add(c).map_err(|e| format!("{}: {e}", file.display()))?;
            }
        }
        None => {
            for c in rustls_native_certs::load_native_certs().certs {
                let _ = roots.add(c);
            }
        }
    }
    // ring builds with cc alone (aws-lc-rs wants cmake); rustls marks it deprecated for its lack
    // of post-quantum key exchange, which a voyage library's traffic can do without for now
    #[allow(deprecated)]
    let provider = std::sync::Arc::new(rustls::crypto::ring::default_provider());
    let config = rustls::ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| e.to_string())?
        .with_root_certificates(roots)
        .with_no_client_auth();
    Ok(tokio_postgres_rustls::MakeRustlsConnect::new(config))
}

fn home() -> Option<PathBuf> {
    std::env::var_os("HOME").filter(|h| !h.is_empty()).map(PathBuf::from)
}

fn root_cert_file() -> Option<PathBuf> {
    if let Some(f) = std::env::var_os("PGSSLROOTCERT").filter(|f| !f.is_empty()) {
        return Some(PathBuf::from(f));
    }
    home().map(|h| h.join(".postgresql/root.crt")).filter(|f| f.is_file())
}

/// The password for `user` at `host:port/db` from the password file, as libpq finds it.
fn password_from_file(host: &str, port: u16, db: &str, user: &str) -> Option<String> {
    let file = std::env::var_os("PGPASSFILE")
        .filter(|f| !f.is_empty())
        .map(PathBuf::from)
        .or_else(|| home().map(|h| h.join(".pgpass")))?;
    if !private(&file) {
        eprintln!("warning: {} is readable by others and is ignored (chmod 600 it)", file.display());
        return None;
    }
    pgpass_lookup(&std::fs::read_to_string(&file).ok()?, host, port, db, user)
}

#[cfg(unix)]
fn private(file: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(file).is_ok_and(|m| m.permissions().mode() & 0o077 == 0)
}

#[cfg(not(unix))]
fn private(_: &Path) -> bool {
    true
}

/// libpq's password file: `host:port:database:user:password` per line, `*` matching anything,
/// `\:` and `\\` escaping, `#` starting a comment; the first line that matches wins.
pub fn pgpass_lookup(text: &str, host: &str, port: u16, db: &str, user: &str) -> Option<String> {
    let port = port.to_string();
    for line in text.lines() {
        if line.trim_start().starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let fields = split_pgpass(line);
        if fields.len() != 5 {
            continue;
        }
        let want = [host, port.as_str(), db, user];
        if fields[..4].iter().zip(want).all(|(f, w)| f == "*" || f == w) {
            return Some(fields[4].clone());
        }
    }
    None
}

fn split_pgpass(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => {
                if let Some(n) = chars.next() {
                    fields.last_mut().expect("a field").push(n);
                }
            }
            // the password, the last field, may hold colons only escaped, as in libpq
            ':' if fields.len() < 5 => fields.push(String::new()),
            c => fields.last_mut().expect("a field").push(c),
        }
    }
    fields
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_password_file_is_read_as_libpq_reads_it() {
        let text = "# fleet\n\
                    db.fleet.example:5432:library:ship7:s3cr\\:et\n\
                    *:*:*:lookout_admin:admin\\\\pw\n\
                    broken:line\n";
        assert_eq!(pgpass_lookup(text, "db.fleet.example", 5432, "library", "ship7").as_deref(), Some("s3cr:et"));
        assert_eq!(pgpass_lookup(text, "db.fleet.example", 5433, "library", "ship7"), None);
        assert_eq!(pgpass_lookup(text, "10.0.0.1", 6000, "x", "lookout_admin").as_deref(), Some("admin\\pw"));
        assert_eq!(pgpass_lookup(text, "10.0.0.1", 6000, "x", "nobody"), None);
    }

    #[test]
    fn a_password_in_the_url_is_refused_and_not_repeated() {
        let e = Server::parse("postgresql://ship7:hunter2@db.example/library").unwrap_err().to_string();
        assert!(e.contains("PGPASSWORD") && e.contains("ship7:***@db.example"), "{e}");
        assert!(!e.contains("hunter2"), "{e}");
        let e = Server::parse("/tmp/library.db").unwrap_err().to_string();
        assert!(e.contains("postgresql://"), "{e}");
    }

    #[test]
    fn a_url_names_user_host_and_database_for_messages() {
        let s = Server::parse("postgresql://ship7@db.example:6543/library?sslmode=require").unwrap();
        assert_eq!(s.at, "ship7@db.example:6543/library");
        assert!(is_server_url("postgres://x@y/z") && !is_server_url("library.db"));
    }
}
