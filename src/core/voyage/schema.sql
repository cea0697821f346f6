-- The voyage database, schema version 3 (see mod.rs for what each table holds).
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS voyages (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL,
    kind TEXT NOT NULL,
    scenario TEXT,
    started_us INTEGER NOT NULL,
    ended_us INTEGER,
    is_reference INTEGER NOT NULL DEFAULT 0
);
CREATE TABLE IF NOT EXISTS nav_samples (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL, lon REAL, cog_deg REAL, sog_kn REAL, heading_deg REAL,
    roll_deg REAL, pitch_deg REAL, yaw_rate_deg_s REAL,
    acc_x_ms2 REAL, acc_y_ms2 REAL, acc_z_ms2 REAL,
    source TEXT NOT NULL, quality TEXT
);
CREATE INDEX IF NOT EXISTS nav_samples_time ON nav_samples(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS nmea_raw (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    line TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS nmea_raw_time ON nmea_raw(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS truth_own_ship (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, heading_deg REAL NOT NULL, cog_deg REAL NOT NULL,
    sog_kn REAL NOT NULL, speed_through_water_kn REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS truth_targets (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    target_id INTEGER NOT NULL, name TEXT NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, course_deg REAL NOT NULL, speed_kn REAL NOT NULL,
    length_m REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS monitor_steps (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, cog_deg REAL NOT NULL, sog_kn REAL NOT NULL,
    xtd_m REAL, in_safe_width INTEGER NOT NULL, eta_ok INTEGER, schedule_offset_s REAL,
    in_history_area INTEGER, lookahead_ok INTEGER NOT NULL, leaves_in_s REAL, horizon_s REAL NOT NULL,
    status TEXT NOT NULL, message TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS monitor_steps_time ON monitor_steps(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS alert_events (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    seq INTEGER NOT NULL,
    time_us INTEGER NOT NULL,
    key TEXT NOT NULL, priority TEXT NOT NULL, state TEXT NOT NULL, what TEXT NOT NULL, text TEXT NOT NULL,
    lat REAL, lon REAL
);
CREATE TABLE IF NOT EXISTS radar_frames (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    lat REAL NOT NULL, lon REAL NOT NULL, cog_deg REAL NOT NULL, metres_per_px REAL NOT NULL,
    width INTEGER NOT NULL, height INTEGER NOT NULL,
    bits_deflate BLOB NOT NULL
);
CREATE INDEX IF NOT EXISTS radar_frames_pos ON radar_frames(lat, lon);
CREATE TABLE IF NOT EXISTS radar_spokes (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    spokes INTEGER NOT NULL,
    batch_deflate BLOB NOT NULL
);
CREATE INDEX IF NOT EXISTS radar_spokes_time ON radar_spokes(voyage_id, time_us);
CREATE TABLE IF NOT EXISTS injected_faults (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    fault_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS commands (
    voyage_id INTEGER NOT NULL REFERENCES voyages(id),
    time_us INTEGER NOT NULL,
    command_json TEXT NOT NULL
);
