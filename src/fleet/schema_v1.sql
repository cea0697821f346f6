-- The fleet library, schema version 1. Tables as in the voyage database (core/voyage/schema.sql)
-- where they hold the same things, with the spatial columns and indexes the questions at sea need.
CREATE EXTENSION IF NOT EXISTS postgis;
CREATE SCHEMA IF NOT EXISTS lookout;
CREATE TABLE lookout.schema_version (
    version integer PRIMARY KEY,
    migrated_at timestamptz NOT NULL DEFAULT now()
);
CREATE TABLE lookout.voyages (
    id bigserial PRIMARY KEY,
    -- stable across files and ships: a hash of kind, name, scenario and start
    uid text NOT NULL UNIQUE,
    -- of everything pushed: the same digest means the same voyage, nothing to do
    digest text NOT NULL,
    name text NOT NULL,
    kind text NOT NULL,
    scenario text,
    started_us bigint NOT NULL,
    ended_us bigint,
    is_reference boolean NOT NULL,
    -- the first GNSS fix: elapsed time for the history area counts from it
    first_fix_us bigint,
    departure geography(Point, 4326),
    track geography(LineString, 4326),
    pushed_at timestamptz NOT NULL DEFAULT now()
);
CREATE INDEX voyages_departure ON lookout.voyages USING gist (departure);
CREATE INDEX voyages_track ON lookout.voyages USING gist (track);
CREATE TABLE lookout.nav_samples (
    voyage_id bigint NOT NULL REFERENCES lookout.voyages(id) ON DELETE CASCADE,
    time_us bigint NOT NULL,
    lat double precision, lon double precision, cog_deg double precision, sog_kn double precision,
    heading_deg double precision, roll_deg double precision, pitch_deg double precision,
    yaw_rate_deg_s double precision, acc_x_ms2 double precision, acc_y_ms2 double precision,
    acc_z_ms2 double precision,
    source text NOT NULL, quality text
);
CREATE INDEX nav_samples_time ON lookout.nav_samples (voyage_id, time_us);
-- The GNSS fixes again, a minute of them to a row (minutes since the voyage's first fix), each
-- fix 24 bytes (time_us as int8, lat and lon as float8, big-endian as int8send/float8send give
-- them): the history area's question reads three rows a voyage instead of 121 and sends them
-- without a header per number, which is what it spent most on. Written by the push from the
-- same fixes as nav_samples holds.
CREATE TABLE lookout.fix_minutes (
    voyage_id bigint NOT NULL REFERENCES lookout.voyages(id) ON DELETE CASCADE,
    minute integer NOT NULL,
    fixes bytea NOT NULL,
    PRIMARY KEY (voyage_id, minute)
);
CREATE TABLE lookout.monitor_steps (
    voyage_id bigint NOT NULL REFERENCES lookout.voyages(id) ON DELETE CASCADE,
    time_us bigint NOT NULL,
    lat double precision NOT NULL, lon double precision NOT NULL,
    cog_deg double precision NOT NULL, sog_kn double precision NOT NULL,
    xtd_m double precision, in_safe_width integer NOT NULL, eta_ok integer,
    schedule_offset_s double precision, in_history_area integer, lookahead_ok integer NOT NULL,
    leaves_in_s double precision, horizon_s double precision NOT NULL,
    status text NOT NULL, message text NOT NULL
);
CREATE INDEX monitor_steps_time ON lookout.monitor_steps (voyage_id, time_us);
CREATE TABLE lookout.radar_frames (
    id bigserial PRIMARY KEY,
    voyage_id bigint NOT NULL REFERENCES lookout.voyages(id) ON DELETE CASCADE,
    time_us bigint NOT NULL,
    lat double precision NOT NULL, lon double precision NOT NULL, cog_deg double precision NOT NULL,
    metres_per_px double precision NOT NULL, width integer NOT NULL, height integer NOT NULL,
    -- the voyage's, here too: the radar fix chooses among a thousand frames near a busy route,
    -- and a join per frame to ask cost more than the rest of the question
    is_reference boolean NOT NULL,
    centre geography(Point, 4326) NOT NULL,
    footprint geography(Polygon, 4326) NOT NULL
);
CREATE INDEX radar_frames_centre ON lookout.radar_frames USING gist (centre) WHERE is_reference;
CREATE INDEX radar_frames_voyage ON lookout.radar_frames (voyage_id);
-- apart, so that choosing a frame reads no image but the one chosen
CREATE TABLE lookout.radar_frame_images (
    frame_id bigint PRIMARY KEY REFERENCES lookout.radar_frames(id) ON DELETE CASCADE,
    bits_deflate bytea NOT NULL
);
