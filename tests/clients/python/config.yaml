# openapi-python-client settings for the client check (tests/clients/run.sh).
project_name_override: satrack-client
package_name_override: satrack_client
# The generated code is type-checked and run, not kept: no formatter needed.
post_hooks: []
