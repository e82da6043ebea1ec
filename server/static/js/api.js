// The service's HTTP API: every call resolves to parsed JSON or throws an ApiError
// carrying the error body's kind and message ({"error": {"kind", "message", ...}}).

export class ApiError extends Error {
  constructor(status, kind, message, extra = {}) {
    super(message);
    this.status = status;
    this.kind = kind;
    this.extra = extra;
  }
}

async function request(method, path, body) {
  const init = { method, headers: { Accept: "application/json" } };
  if (body !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (e) {
    throw new ApiError(0, "network", `expected the service to answer ${method} ${path}, got ${e.message}`);
  }
  if (response.status === 204) return null;
  const data = await response.json().catch(() => null);
  if (!response.ok) {
    const err = (data && data.error) || {};
    const { kind = "http", message = `${method} ${path} answered ${response.status}`, ...extra } = err;
    throw new ApiError(response.status, kind, message, extra);
  }
  return data;
}

export const api = {
  health: () => request("GET", "/api/health"),
  questions: () => request("GET", "/api/questions"),
  episodes: () => request("GET", "/api/episodes"),
  events: (episode) => request("GET", `/api/episodes/${encodeURIComponent(episode)}/events`),
  trajectories: (episode) => request("GET", `/api/episodes/${encodeURIComponent(episode)}/trajectories`),
  parameters: () => request("GET", "/api/params"),
  params: (parameter, query) => request("GET", `/api/params/${encodeURIComponent(parameter)}?${new URLSearchParams(query)}`),
  robot: (name) => request("GET", `/api/robots/${encodeURIComponent(name)}`),
  scene: (episode, t) => request("GET", `/api/episodes/${encodeURIComponent(episode)}/scene?t=${encodeURIComponent(t)}`),
  openQuery: (query, limit) => request("POST", "/api/query", { query, limit }),
  next: (id, limit) => request("POST", `/api/query/${id}/next`, { limit }),
  close: (id) => request("DELETE", `/api/query/${id}`),
};
