// What the page shows, shared by its modules: the drawing's source and API
// answers, the shown time, the target, the ground station and its passes, the
// map view and the catalog.

// The ground track of a drawing: 24 h, a sample every 2 min.
export const TRACK_DURATION_S = 86400;
export const TRACK_STEP_S = 120;

export const state = {
  gen: 0,            // bumps on every Draw: older responses are dropped
  src: null,         // {tle, model, strict, earth, mask} of the current drawing
  elements: null,    // POST /v1/elements response
  t0: null,          // chosen time, ms
  offset: 0,         // seconds after t0 shown by the slider
  span: TRACK_DURATION_S,
  points: [],        // track samples [{t, lon, lat, alt}]
  footprint: null,   // last footprint feature
  orbit: null,       // POST /v1/orbit response + tMs
  target: null,      // {lat, lon}
  attitude: null,    // last attitude response + tMs
  attitudeSeq: 0,
  attitudeShown: 0,
  playing: false,
  timeAuto: true,    // the time field still holds the automatic default
  timeExact: null,   // ms behind the time field when set by the page
  view: { x: -180, y: -90, w: 360, h: 180 },
  station: null,     // {lat, lon, alt, freqMhz, hours}: the ground station
  picking: false,    // the next map click sets the station, not the target
  passes: [],        // POST /v1/passes answer's passes, with aosMs, tcaMs, losMs
  passesSeq: 0,      // bumps on every passes request: older answers are dropped
  selected: -1,      // index in passes of the pass in the sky plot
  passTrack: null,   // {index, points: [{t, az, el, range, rr, shift, received}]}
  rotatorTrack: null, // {index, rotator (the pass's summary), points: [{t, raz, rel}]}
  trackSeq: 0,
  stationLive: null, // look angles at the shown time: {t, az, el, range, rr, shift, received}
  catalog: null,     // last positions response
  camFor: null,      // element set the 3-D camera was aimed for
};

export const currentTime = () => (state.t0 == null ? NaN : state.t0 + state.offset * 1000);
