base: [../wood_contact.yaml]
runs_limit: many
timeout: [1]
set: 3
cases: [a]
axes: {key: seed}
