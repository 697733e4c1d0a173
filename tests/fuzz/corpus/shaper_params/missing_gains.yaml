delta: 0.5
switching: cubic
