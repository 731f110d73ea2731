# expect: stepz
# expect: unknown field `stepz`
inputs: {events: {}, manifest: {}}
stepz: {}
