// ReDoc on the service's own OpenAPI document, from files served by the service itself (a script
// file, not an inline one, so that the Content-Security-Policy can forbid inline scripts).
const root = document.getElementById("redoc");
Redoc.init(root.dataset.openapiUrl, {}, root);
