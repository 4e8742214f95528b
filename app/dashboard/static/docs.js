// Swagger UI on the service's own OpenAPI document, from files served by the service itself: a
// script file rather than an inline one, so that the Content-Security-Policy can forbid inline
// scripts. validatorUrl: null keeps the page from asking an outside validator about the document.
const root = document.getElementById("swagger-ui");
window.ui = SwaggerUIBundle({
  url: root.dataset.openapiUrl,
  domNode: root,
  deepLinking: true,
  presets: [SwaggerUIBundle.presets.apis],
  layout: "BaseLayout",
  validatorUrl: null,
});
