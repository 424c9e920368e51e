-- wrk script: POST /v1/ground-track with a 24 h ISS ground track at 120 s
-- (721 samples, about 30 KB of GeoJSON back).
--
--   wrk -t2 -c32 -d10s --latency -s benches/load/ground_track.lua http://127.0.0.1:18899
--
-- done() prints the latency percentiles, the responses by status (and how many
-- 503s carried Retry-After), the non-2xx count and the socket errors, then one
-- machine-readable line starting with "RESULT" that benches/load/run.sh reads.
--
-- With "-- per-status" after the URL it also times each request itself and
-- reports the 2xx and the 503 latencies apart (the load-shedding check). That
-- timing is exact only with one connection per thread (-t equal to -c): wrk
-- does not say which connection a response came on, so each thread keeps the
-- start time of its one request in flight.
--
-- Each thread runs in its own Lua state. The counters live in plain C memory
-- that the main state allocates for each thread in setup(), so done() reads
-- them directly (wrk's thread:get copies only small flat values reliably).
-- Requires wrk built with LuaJIT (Debian's is).

local ffi = require("ffi")
ffi.cdef [[
typedef struct { long tv_sec; long tv_nsec; } satrack_bench_timespec;
int clock_gettime(int clock_id, satrack_bench_timespec *tp);
void *calloc(size_t nmemb, size_t size);
]]

local CLOCK_MONOTONIC = 1
local now_ts = ffi.new("satrack_bench_timespec")
local function now_us()
    ffi.C.clock_gettime(CLOCK_MONOTONIC, now_ts)
    return tonumber(now_ts.tv_sec) * 1e6 + tonumber(now_ts.tv_nsec) / 1e3
end

-- The JSON body. A long-bracket string keeps the backslashes, so the TLE's
-- line breaks reach the server as JSON "\n" escapes.
local body = [[{"tle":"ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577","start":"2023-07-05T00:00:00Z","duration_s":86400,"step_s":120}]]

wrk.method = "POST"
wrk.path = "/v1/ground-track"
wrk.body = body
wrk.headers["Content-Type"] = "application/json"
wrk.headers["Accept"] = "application/geo+json, application/json"

-- Layout of one thread's counters (one double each).
local STATUS_SLOTS = 600                    -- [status] for 0..599
local RETRY_AFTER = STATUS_SLOTS            -- 503s that carried Retry-After
local BUCKET_RATIO = 1.01                   -- latency histogram: 1 % wide buckets
local BUCKETS = 2000                        -- from 1 us up to about 7 min
local LOG_RATIO = math.log(BUCKET_RATIO)
local CLASSES = { "2xx", "503", "other" }
local HIST = { ["2xx"] = STATUS_SLOTS + 1, ["503"] = STATUS_SLOTS + 1 + BUCKETS,
    other = STATUS_SLOTS + 1 + 2 * BUCKETS }
local SLOTS = STATUS_SLOTS + 1 + 3 * BUCKETS

local function bucket_of(us)
    if us < 1 then
        return 0
    end
    local b = math.floor(math.log(us) / LOG_RATIO)
    if b >= BUCKETS then
        b = BUCKETS - 1
    end
    return b
end

local function bucket_upper_us(b)
    return BUCKET_RATIO ^ (b + 1)
end

-- Main state -------------------------------------------------------------

regions = {}      -- one double[SLOTS] per thread (counts stay exact below 2^53)

function setup(thread)
    local region = ffi.cast("double *", ffi.C.calloc(SLOTS, 8))
    table.insert(regions, region)
    -- A pointer fits a Lua number exactly (user-space addresses are < 2^53).
    thread:set("region_address", tonumber(ffi.cast("uintptr_t", region)))
end

-- Thread state -----------------------------------------------------------

local counters = nil
local per_status = false
local started = nil
local request_bytes = nil

function init(args)
    counters = ffi.cast("double *", region_address)
    for _, arg in pairs(args) do
        if arg == "per-status" or arg == "--per-status" then
            per_status = true
        end
    end
    -- Built here, after wrk.init has set the Host header.
    request_bytes = wrk.format()
end

function request()
    if per_status then
        started = now_us()
    end
    return request_bytes
end

function response(status, headers, _)
    if status >= 0 and status < STATUS_SLOTS then
        counters[status] = counters[status] + 1
    end
    if status == 503 then
        for name, _ in pairs(headers) do
            if string.lower(name) == "retry-after" then
                counters[RETRY_AFTER] = counters[RETRY_AFTER] + 1
                break
            end
        end
    end
    if per_status and started then
        local class = (status >= 200 and status < 300) and "2xx" or (status == 503 and "503" or "other")
        local slot = HIST[class] + bucket_of(now_us() - started)
        counters[slot] = counters[slot] + 1
        started = nil
    end
end

-- Report (main state) ----------------------------------------------------

local function ms(us)
    if us == nil then
        return "n/a"
    end
    return string.format("%.2f", us / 1000)
end

-- Percentile from a merged histogram: the upper edge of the bucket holding it.
local function hist_percentile(hist, total, p)
    if total == 0 then
        return nil
    end
    local rank = math.max(1, math.ceil(p / 100 * total))
    local seen = 0
    for b = 0, BUCKETS - 1 do
        seen = seen + hist[b]
        if seen >= rank then
            return bucket_upper_us(b)
        end
    end
    return bucket_upper_us(BUCKETS - 1)
end

function done(summary, latency, requests)
    local counts, retry_after = {}, 0
    local hist, timed = {}, {}
    for _, class in ipairs(CLASSES) do
        hist[class], timed[class] = {}, 0
        for b = 0, BUCKETS - 1 do
            hist[class][b] = 0
        end
    end
    for _, region in ipairs(regions) do
        for status = 0, STATUS_SLOTS - 1 do
            local n = tonumber(region[status])
            if n > 0 then
                counts[status] = (counts[status] or 0) + n
            end
        end
        retry_after = retry_after + tonumber(region[RETRY_AFTER])
        for _, class in ipairs(CLASSES) do
            local base = HIST[class]
            for b = 0, BUCKETS - 1 do
                local n = tonumber(region[base + b])
                if n > 0 then
                    hist[class][b] = hist[class][b] + n
                    timed[class] = timed[class] + n
                end
            end
        end
    end

    local codes, responses, ok, non2xx, shed, other5xx = {}, 0, 0, 0, 0, 0
    for status, n in pairs(counts) do
        table.insert(codes, status)
        responses = responses + n
        if status >= 200 and status < 300 then
            ok = ok + n
        else
            non2xx = non2xx + n
            if status == 503 then
                shed = shed + n
            elseif status >= 500 then
                other5xx = other5xx + n
            end
        end
    end
    table.sort(codes)

    local seconds = summary.duration / 1e6
    local e = summary.errors
    local socket_errors = e.connect + e.read + e.write + e.timeout
    local p50, p90, p99 = latency:percentile(50), latency:percentile(90), latency:percentile(99)

    io.write("\n--- ground-track load ---\n")
    io.write(string.format("requests %d in %.2f s: %.1f req/s, %.1f MB/s\n", summary.requests, seconds,
        summary.requests / seconds, summary.bytes / seconds / 1e6))
    io.write(string.format("latency (all) p50 %s ms  p90 %s ms  p99 %s ms  max %s ms\n", ms(p50), ms(p90),
        ms(p99), ms(latency.max)))
    local parts = {}
    for _, status in ipairs(codes) do
        table.insert(parts, string.format("%d: %d", status, counts[status]))
    end
    io.write("responses by status: " .. (#parts > 0 and table.concat(parts, ", ") or "none") .. "\n")
    io.write(string.format("non-2xx responses: %d (503: %d, %d of them with Retry-After; other 5xx: %d)\n",
        non2xx, shed, retry_after, other5xx))
    io.write(string.format("socket errors: connect %d, read %d, write %d, timeout %d\n", e.connect, e.read,
        e.write, e.timeout))

    local extra = ""
    local any_timed = timed["2xx"] + timed["503"] + timed.other > 0
    if any_timed then
        for _, class in ipairs(CLASSES) do
            local n = timed[class]
            if n > 0 then
                io.write(string.format("latency (%s, %d timed) p50 %s ms  p90 %s ms  p99 %s ms\n", class, n,
                    ms(hist_percentile(hist[class], n, 50)), ms(hist_percentile(hist[class], n, 90)),
                    ms(hist_percentile(hist[class], n, 99))))
            end
        end
        extra = string.format(" ok_p50_ms=%s ok_p99_ms=%s shed_p50_ms=%s shed_p99_ms=%s",
            ms(hist_percentile(hist["2xx"], timed["2xx"], 50)), ms(hist_percentile(hist["2xx"], timed["2xx"], 99)),
            ms(hist_percentile(hist["503"], timed["503"], 50)), ms(hist_percentile(hist["503"], timed["503"], 99)))
    end

    io.write(string.format(
        "RESULT requests=%d seconds=%.3f rps=%.1f p50_ms=%s p90_ms=%s p99_ms=%s max_ms=%s responses=%d ok=%d " ..
        "non2xx=%d shed503=%d shed503_retry_after=%d other5xx=%d socket_errors=%d connect=%d read=%d write=%d " ..
        "timeout=%d%s\n",
        summary.requests, seconds, summary.requests / seconds, ms(p50), ms(p90), ms(p99), ms(latency.max),
        responses, ok, non2xx, shed, retry_after, other5xx, socket_errors, e.connect, e.read, e.write, e.timeout,
        extra))
end
