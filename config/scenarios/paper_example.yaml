# The worked example of paper §5.4 for 'cobot1' with five participants.
#   Retained topics (content): research (9), architecture (7), people (11), history (10).
#   After removing what the participants heard: research 7 (I=4, D=3),
#   architecture 6 (I=4, D=2), people 6 (I=3, D=3); history is dropped.
#   P: architecture 3, people 3, research 2 (anna is interested in research but has
#   heard all of it). With 5 participants and threshold 0.5, details count from P=3.
#   CG: architecture 3x6=18, people 3x6=18, research 2x4=8.
#   architecture is covered by cobot2, so people is selected.
# cobot1 also knows 'art' (nobody is interested) and dave likes 'food' (cobot1 does not
# know it): step 1 of Fig. 7 leaves both out.
robot: cobot1
location: Office-7001
topics: [research, architecture, people, history, art]
detail_threshold: 0.5

participants:
  - id: anna
    interests: [architecture, history, research]
    knowledge: [a7, h1, h2, h3, h4, h5, h6, h7, h8, h9, h10,
                r1, r2, r3, r4, r5, r6, r7, r8, r9]
    profile: {name: Anna, origin: Portugal}
  - id: ben
    interests: [architecture, history]
    knowledge: [a1, a7, h1, h2, h3, h4, h5, h6, h7, h8, h9, h10]
    profile: {name: Ben, origin: Belgium}
  - id: carla
    interests: [architecture, people]
    knowledge: [a7, p4, p5, p6, p10, p11]
  - id: dave
    interests: [people, research, food]
    knowledge: [p4, p5, p6, p10, p11, r5, r9]
  - id: eva
    interests: [people, research]
    knowledge: [p1, p4, p5, p6, p10, p11, r5, r9]

contents:
  # architecture: 7 items, a7 heard by all three interested -> 6 left (I=4, D=2)
  - {id: a1, topic: architecture, level: introduction, location: Office-7215, details: [a5]}
  - {id: a2, topic: architecture, level: introduction, location: Office-7230, details: [a6]}
  - {id: a3, topic: architecture, level: introduction, location: Office-4015}
  - {id: a4, topic: architecture, level: introduction, location: Office-7240, details: [a7]}
  - {id: a5, topic: architecture, level: details, location: Office-7215}
  - {id: a6, topic: architecture, level: details, location: Office-7230}
  - {id: a7, topic: architecture, level: details, location: Office-7240}
  # people: 11 items, p4 p5 p6 p10 p11 heard by all three interested -> 6 left (I=3, D=3)
  - {id: p1, topic: people, level: introduction, location: Office-7105, details: [p7]}
  - {id: p2, topic: people, level: introduction, location: Office-7110, details: [p8]}
  - {id: p3, topic: people, level: introduction, location: Office-4010, details: [p9]}
  - {id: p4, topic: people, level: introduction, location: Office-1005, details: [p10]}
  - {id: p5, topic: people, level: introduction, location: Lobby-1, details: [p11]}
  - {id: p6, topic: people, level: introduction, location: Office-7110}
  - {id: p7, topic: people, level: details, location: Office-7105}
  - {id: p8, topic: people, level: details, location: Office-7110}
  - {id: p9, topic: people, level: details, location: Office-4010}
  - {id: p10, topic: people, level: details, location: Office-1005}
  - {id: p11, topic: people, level: details, location: Lobby-1}
  # research: 9 items, r5 r9 heard by dave and eva (anna heard all) -> 7 left (I=4, D=3)
  - {id: r1, topic: research, level: introduction, location: Office-7412, details: [r6, r9]}
  - {id: r2, topic: research, level: introduction, location: Office-7420, details: [r7]}
  - {id: r3, topic: research, level: introduction, location: Office-3012, details: [r8]}
  - {id: r4, topic: research, level: introduction, location: Office-3020}
  - {id: r5, topic: research, level: introduction, location: Office-7420}
  - {id: r6, topic: research, level: details, location: Office-7412}
  - {id: r7, topic: research, level: details, location: Office-7420}
  - {id: r8, topic: research, level: details, location: Office-3012}
  - {id: r9, topic: research, level: details, location: Office-7412}
  # history: 10 items, all heard by anna and ben (the only ones interested) -> dropped
  - {id: h1, topic: history, level: introduction, location: Lobby-1}
  - {id: h2, topic: history, level: introduction, location: Office-1005}
  - {id: h3, topic: history, level: introduction, location: Office-7001}
  - {id: h4, topic: history, level: introduction, location: Office-3001}
  - {id: h5, topic: history, level: introduction, location: Office-4010}
  - {id: h6, topic: history, level: details, location: Lobby-1}
  - {id: h7, topic: history, level: details, location: Office-1005}
  - {id: h8, topic: history, level: details, location: Office-7001}
  - {id: h9, topic: history, level: details, location: Office-3001}
  - {id: h10, topic: history, level: details, location: Office-4010}
  # topics left out by step 1
  - {id: art1, topic: art, level: introduction, location: Office-7230}
  - {id: f1, topic: food, level: introduction, location: Office-7001}

locations:
  - {id: Office-7001, floor: 7, x: 0.0, y: 0.0}
  - {id: Elevator-7, floor: 7, x: 5.0, y: 2.0, kind: elevator}
  - {id: Office-7105, floor: 7, x: 6.0, y: 8.0}
  - {id: Office-7110, floor: 7, x: 10.0, y: 10.0}
  - {id: Office-7215, floor: 7, x: 21.5, y: 0.0}
  - {id: Office-7230, floor: 7, x: 30.0, y: 0.0}
  - {id: Office-7240, floor: 7, x: 40.0, y: 0.0}
  - {id: Office-7412, floor: 7, x: 12.0, y: 4.0}
  - {id: Office-7420, floor: 7, x: 20.0, y: 4.0}
  - {id: Elevator-4, floor: 4, x: 5.0, y: 2.0, kind: elevator}
  - {id: Office-4010, floor: 4, x: 10.0, y: 2.0}
  - {id: Office-4015, floor: 4, x: 15.0, y: 5.0}
  - {id: Elevator-3, floor: 3, x: 5.0, y: 2.0, kind: elevator}
  - {id: Office-3001, floor: 3, x: 0.0, y: 0.0}
  - {id: Office-3012, floor: 3, x: 12.0, y: 3.0}
  - {id: Office-3020, floor: 3, x: 20.0, y: 3.0}
  - {id: Elevator-1, floor: 1, x: 5.0, y: 2.0, kind: elevator}
  - {id: Lobby-1, floor: 1, x: 0.0, y: 10.0}
  - {id: Office-1005, floor: 1, x: 5.0, y: 8.0}

other_robots:
  - {id: cobot2, topic: architecture, location: Office-3001}
  - {id: cobot3, topic: history, location: Lobby-1}
