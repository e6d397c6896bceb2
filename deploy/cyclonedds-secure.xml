<?xml version="1.0" encoding="UTF-8" ?>
<!--
  DDS Security of one lab process (docs/security.md): given after the lab's
  configuration, as in
    CYCLONEDDS_URI=file://.../cyclonedds-lab.xml,file://.../cyclonedds-secure.xml
  Cyclone DDS merges the two. The environment names the identity:
    IVES_PKI                the folder deploy/ives-pki made (absolute path)
    IVES_IDENTITY           the service whose certificate, key and permissions
                            the process holds (road, srm, tire, controller,
                            plant, recorder)
    IVES_DDS_SECURITY_LIBS  the folder of Cyclone's security plugins
                            (libdds_security_auth.so, _ac, _crypto)
  deploy/ives-lab sets all three for each process it starts.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <Security>
      <Authentication>
        <Library path="${IVES_DDS_SECURITY_LIBS}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication" />
        <IdentityCA>file:${IVES_PKI}/ca.pem</IdentityCA>
        <IdentityCertificate>file:${IVES_PKI}/${IVES_IDENTITY}.pem</IdentityCertificate>
        <PrivateKey>file:${IVES_PKI}/${IVES_IDENTITY}.key</PrivateKey>
      </Authentication>
      <Cryptographic>
        <Library path="${IVES_DDS_SECURITY_LIBS}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto" />
      </Cryptographic>
      <AccessControl>
        <Library path="${IVES_DDS_SECURITY_LIBS}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control" />
        <PermissionsCA>file:${IVES_PKI}/ca.pem</PermissionsCA>
        <Governance>file:${IVES_PKI}/governance.p7s</Governance>
        <Permissions>file:${IVES_PKI}/${IVES_IDENTITY}.permissions.p7s</Permissions>
      </AccessControl>
    </Security>
  </Domain>
</CycloneDDS>
