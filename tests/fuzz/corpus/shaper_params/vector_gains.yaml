fth: 0.5
k: [10, 20, 30]
ko: 50
delta: 0.5
switching: cubic
