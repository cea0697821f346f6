-- The least a ship's role needs on a fleet library (README "A fleet's library of earlier
-- voyages"): read everything, add voyages, and replace its own older state of a voyage (a
-- delete cascades through the voyage's rows). It creates, alters and drops nothing; the owner's
-- role made the schema (its first push) and runs the migrations.
-- Run as the owner, once the library exists:  psql "$OWNER_URL" -f assets/fleet/ship_role.sql
GRANT USAGE ON SCHEMA lookout TO lookout_ship;
GRANT SELECT ON ALL TABLES IN SCHEMA lookout TO lookout_ship;
GRANT INSERT, DELETE ON lookout.voyages, lookout.nav_samples, lookout.fix_minutes, lookout.monitor_steps,
    lookout.radar_frames, lookout.radar_frame_images TO lookout_ship;
GRANT USAGE ON ALL SEQUENCES IN SCHEMA lookout TO lookout_ship;
