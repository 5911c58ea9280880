# Protocol test: three participants that exchange values every window.
name: sync_pair
seed: 7
duration_s: 20
window_s: 0.2
participants:
  - {name: alpha, peers: [beta, gamma]}
  - {name: beta, peers: [alpha]}
  - {name: gamma, peers: [alpha, beta]}
