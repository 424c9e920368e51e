# Redocly CLI's lint of the committed document (.ci/run runs
# `redocly lint --config openapi/redocly.yaml`): the recommended rules, errors
# fail CI.
extends:
  - recommended
rules:
  # Every operation declares its 4xx (the document's own test checks the
  # same) and every path has an operation id, summary and tag.
  operation-4xx-response: error
  operation-operationId: error
  operation-summary: error
  operation-tag-defined: error
  info-license: error
  info-license-strict: error
  security-defined: error
  no-server-example.com: error
apis:
  satrack:
    root: openapi.json
