-- The mixed query load of bench/bench_http.py for wrk (https://github.com/wg/wrk, 4.x).
--
--   wrk -t8 -c8 -d20s -s bench/wrk_mix.lua http://127.0.0.1:PORT -- BODIES_FILE JOIN_EVERY CLIENTS TAG
--
-- Run it with as many threads as connections (-tN -cN): wrk keeps one Lua state per thread, so
-- one connection per thread is one client, as each Python client thread is one. BODIES_FILE
-- holds one request per line, "kind<TAB>JSON body" (bench_http.py writes it): the simple kinds
-- take turns, and the line of kind "verbatim" is every JOIN_EVERY-th query (0: never). Each query
-- is a POST /api/query; an answer with more solutions ("more":true) is closed next with
-- DELETE /api/query/{id}, as the Python clients do. A POST that is not 200, or a DELETE that is
-- not 204, is an error. With CLIENTS = each, each connection is its own client (header
-- X-KB-Client: bench-TAG-0, bench-TAG-1, ...); with CLIENTS = one, all are one client
-- (X-KB-Client: bench-TAG), so the service's per-client caps hold for all of them. Give every run
-- its own TAG: when wrk stops, the queries it had opened and not yet closed stay open (until the
-- service's idle timeout) and would count against the next run's clients of the same name.
-- At the end it prints one line, "wrk-mix {json}", with the counts bench_http.py reads, and the
-- requests each service process answered (its X-KB-Worker header, if it sends one).

local bodies, verbatim = {}, nil
local join_every, client = 10, nil
local n_query, pending = 0, nil
counts = { requests = 0, queries = 0, closes = 0, errors = 0 }
workers = {}
local threads, next_index = {}, 0

function setup(thread)
  thread:set("index", next_index)
  next_index = next_index + 1
  table.insert(threads, thread)
end

function init(args)
  for line in io.lines(args[1]) do
    local kind, body = line:match("^([^\t]+)\t(.*)$")
    if kind == "verbatim" then
      verbatim = body
    elseif kind then
      table.insert(bodies, body)
    end
  end
  join_every = tonumber(args[2] or "10")
  local tag = args[4] or "0"
  client = (args[3] == "one") and ("bench-" .. tag) or ("bench-" .. tag .. "-" .. index)
  n_query = index  -- the Python client k starts its sequence at k
end

local function headers()
  return { ["Content-Type"] = "application/json", ["X-KB-Client"] = client }
end

function request()
  if pending then
    local id = pending
    pending = nil
    return wrk.format("DELETE", "/api/query/" .. id, headers())
  end
  local body
  if join_every > 0 and verbatim and n_query % join_every == join_every - 1 then
    body = verbatim
  else
    body = bodies[(n_query % #bodies) + 1]
  end
  n_query = n_query + 1
  return wrk.format("POST", "/api/query", headers(), body)
end

function response(status, hdrs, body)
  counts.requests = counts.requests + 1
  local w = hdrs["x-kb-worker"] or hdrs["X-KB-Worker"]
  if w then
    workers[w] = (workers[w] or 0) + 1
  end
  if body and body:sub(1, 6) == '{"id":' then  -- an answer to a query
    counts.queries = counts.queries + 1
    if status ~= 200 then
      counts.errors = counts.errors + 1
    elseif body:find('"more":true', 1, true) then
      pending = body:match('^{"id":(%d+)')
    end
  elseif status == 204 then
    counts.closes = counts.closes + 1
  else
    counts.errors = counts.errors + 1
  end
end

function done(summary, latency, requests)
  local total = { requests = 0, queries = 0, closes = 0, errors = 0 }
  local per_worker = {}
  for _, t in ipairs(threads) do
    local c = t:get("counts")
    for k, _ in pairs(total) do
      total[k] = total[k] + c[k]
    end
    for w, n in pairs(t:get("workers")) do
      per_worker[w] = (per_worker[w] or 0) + n
    end
  end
  local parts = {}
  for w, n in pairs(per_worker) do
    table.insert(parts, string.format('"%s":%d', w, n))
  end
  local e = summary.errors
  io.write(string.format(
    'wrk-mix {"requests":%d,"queries":%d,"closes":%d,"errors":%d,"socket_errors":%d,"non_2xx":%d,' ..
    '"duration_s":%.3f,"p50_ms":%.3f,"p99_ms":%.3f,"workers":{%s}}\n',
    total.requests, total.queries, total.closes, total.errors, e.connect + e.read + e.write + e.timeout,
    e.status, summary.duration / 1e6, latency:percentile(50) / 1000.0, latency:percentile(99) / 1000.0,
    table.concat(parts, ",")))
end
