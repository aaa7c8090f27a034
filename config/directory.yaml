# Directory.people2office: who sits where. Names match case- and space-insensitively.
offices:
  Manuela Veloso: Office-7002
  Brian Coltrane: Office-7412
  Reid Simmons: Office-3001
  Anna Hristoskova: Office-7001
  Carlos Aguero: Office-5005
