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

async function request(method, path, body, signal) {
  const init = { method, headers: { Accept: "application/json" }, signal };
  if (body !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (e) {
    if (e.name === "AbortError") throw new ApiError(0, "aborted", `${method} ${path} was stopped`);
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
  // A signal (AbortController) stops waiting: the service notices the closed request and stops the query.
  // The ticket names the query before its first page (and its id) came back, for cancel(ticket).
  openQuery: (query, limit, signal, ticket) => request("POST", "/api/query", { query, limit, ticket }, signal),
  cancel: (ticket) => request("DELETE", `/api/query?ticket=${encodeURIComponent(ticket)}`),
  // The cursor of the last page: whichever process of the service the request reaches goes on with the query.
  next: (id, limit, signal, cursor) => request("POST", `/api/query/${id}/next`, { limit, cursor }, signal),
  plots: (episode) => request("GET", `/api/plots/episodes/${encodeURIComponent(episode)}`),
  results: () => request("GET", "/api/plots/results"),
  close: (id) => request("DELETE", `/api/query/${id}`),
};
