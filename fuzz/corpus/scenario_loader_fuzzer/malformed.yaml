name: [a, b
seed: {
