# Directory.people2office: who sits where. Visitors may give a first name, a surname or a
# close spelling, in any letter case (mrtm.behaviours.directory).
offices:
  Manuela Veloso: Office-7002
  Brian Coltrane: Office-7412
  Reid Simmons: Office-3001
  Anna Hristoskova: Office-7001
  Carlos Aguero: Office-5005
  Manuel Ruiz: Office-4010
